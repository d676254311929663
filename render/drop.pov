// pcsph shot: a drop falling into a pool. Low close-up view, level with the pool surface.
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 14 }
#include "water.inc"

camera {
  perspective
  location DomainCenter + <0.15 * DomainExtent, -0.05 * DomainSize.y, -1.05 * DomainExtent>
  look_at DomainCenter - <0, 0.15 * DomainSize.y, 0>
  right x * image_width / image_height
  angle 48
}
SkyAndSun(<0.5, 1.0, -0.4>)
Terrain_or_Floor()
WaterObject()
