// pcsph shot: dam break over a wet bed (Bao et al. 2009). A low side view through the tank's
// glass front wall, framing the tank's length and the lower half of its height, where the
// jet and the breaking waves are (render wide: e.g. --width 800 --height 260). Sim z up is
// POV y up.
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 12 }
#include "water.inc"

camera {
  perspective
  location <DomainMin.x + 0.47 * DomainSize.x, DomainMin.y + 0.42 * DomainSize.y, DomainMin.z - 0.9 * DomainSize.x>
  look_at <DomainMin.x + 0.47 * DomainSize.x, DomainMin.y + 0.14 * DomainSize.y, DomainMin.z + 0.5 * DomainSize.z>
  right x * image_width / image_height
  angle 50
}
SkyAndSun(<0.4, 1.0, -0.6>)
Terrain_or_Floor()
// The tank's back wall.
box { <DomainMin.x, DomainMin.y, DomainMax.z>, <DomainMax.x, DomainMax.y, DomainMax.z + 0.02 * DomainExtent>
  texture { pigment { rgb <0.85, 0.85, 0.82> } finish { diffuse 0.7 } } }
WaterObject()
