// pcsph shot: casa2009, ORTHOGRAPHIC top-down view of the whole domain as the paper's figure
// (map view: image right = sim +x, image up = sim +y, which is POV +z). The sun stands high
// and a little to the south-west so the letters cast short soft shadows through the water.
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 8 }
#include "water.inc"

#declare Aspect = image_width / image_height;
#declare ViewH = max(DomainSize.z, DomainSize.x / Aspect) * 1.04;
camera {
  orthographic
  location <DomainCenter.x, DomainMax.y + DomainExtent, DomainCenter.z>
  direction -y
  up z * ViewH
  right x * ViewH * Aspect
}
SkyAndSun(<-0.25, 1.0, -0.35>)
Terrain_or_Floor()
WaterObject()
