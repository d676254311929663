// pcsph shot: dam break over a wet bed (Bao et al. 2009). Perspective view from the front,
// slightly above, looking at the middle of the domain. Sim z up is POV y up.
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 12 }
#include "water.inc"

camera {
  perspective
  location DomainCenter + <0, 0.55 * DomainExtent, -1.25 * DomainExtent>
  look_at DomainCenter - <0, 0.1 * DomainSize.y, 0>
  right x * image_width / image_height
  angle 50
}
SkyAndSun(<0.4, 1.0, -0.6>)
Terrain_or_Floor()
// The tank's back wall.
box { <DomainMin.x, DomainMin.y, DomainMax.z>, <DomainMax.x, DomainMax.y, DomainMax.z + 0.02 * DomainExtent>
  texture { pigment { rgb <0.85, 0.85, 0.82> } finish { diffuse 0.7 } } }
WaterObject()
