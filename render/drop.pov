// pcsph shot: a drop floating in zero gravity at the domain centre (Bao et al. 2009,
// experiment 3). Close-up aimed at the centre, slightly from above, over a tiled floor
// (tiles of a tenth of the domain) that the drop refracts. Square images fit the drop best.
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 14 }
#declare TileSize = (DomainMax.x - DomainMin.x) / 10;
#include "water.inc"

camera {
  perspective
  location DomainCenter + <0.2 * DomainExtent, 0.13 * DomainSize.y, -1.4 * DomainExtent>
  look_at DomainCenter
  right x * image_width / image_height
  angle 48
}
SkyAndSun(<0.5, 1.0, -0.4>)
plane { y, DomainMin.y texture { TileTexture } }
WaterObject()
