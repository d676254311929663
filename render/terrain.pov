// pcsph shot: a flood over real terrain. High oblique view from the south-west corner, the
// whole model in frame, the sun low from the south-east so the relief and the flow's edges
// cast soft shadows. Shallow sheets are tinted through WaterFade (10 spacings) and show the
// ground under them. 16:9.
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 10 }
#include "water.inc"

camera {
  perspective
  location DomainCenter + <-0.62 * DomainSize.x, 1.05 * DomainExtent, -0.78 * DomainSize.z>
  look_at DomainCenter - <0.0, 0.3 * DomainSize.y, 0.02 * DomainSize.z>
  right x * image_width / image_height
  angle 52
}
SkyAndSun(<0.6, 0.8, -0.5>)
Terrain_or_Floor()
WaterObject()
