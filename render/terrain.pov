// pcsph shot: a flood over real terrain. High oblique view from the south-west corner.
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 10 }
#include "water.inc"

camera {
  perspective
  location DomainCenter + <-0.75 * DomainSize.x, 0.9 * DomainExtent, -0.9 * DomainSize.z>
  look_at DomainCenter - <0, 0.25 * DomainSize.y, 0>
  right x * image_width / image_height
  angle 55
}
SkyAndSun(<-0.3, 1.0, -0.5>)
Terrain_or_Floor()
WaterObject()
