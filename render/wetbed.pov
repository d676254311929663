// pcsph shot: dam break over a wet bed (Bao et al. 2009, experiment 4). Seen from the side
// and above (about 45° down) through the tank's (left out) glass front, as the paper's
// figures: the whole tank length, the collapsing column, the jet where it meets the bed and
// the breaking waves, over a tiled floor that shows through the shallow bed. The back and end
// walls are drawn to half the tank's height (0.45 m, the column's) so they frame rather than
// fill the picture. 16:9 (render.sh's default 1280 × 720). Sim z up is POV y up.
#version 3.7;
global_settings { assumed_gamma 1.0 max_trace_level 12 }
#include "water.inc"

#declare L = DomainSize.x;
#declare WallTop = DomainMin.y + 0.5 * DomainSize.y;
#declare WallT = 0.01 * L;
camera {
  perspective
  location <DomainMin.x + 0.5 * L, DomainMin.y + 0.72 * L, DomainMin.z - 0.72 * L>
  look_at <DomainMin.x + 0.5 * L, DomainMin.y + 0.04 * L, DomainMin.z + 0.6 * DomainSize.z>
  right x * image_width / image_height
  angle 50
}
SkyAndSun(<0.35, 1.0, -0.45>)
// Ground outside the tank, then the tank: tiled floor, back wall, both end walls.
plane { y, DomainMin.y - WallT texture { GroundTexture } }
box { <DomainMin.x - WallT, DomainMin.y - WallT, DomainMin.z>, <DomainMax.x + WallT, DomainMin.y, DomainMax.z + WallT>
  texture { TileTexture } }
box { <DomainMin.x - WallT, DomainMin.y, DomainMax.z>, <DomainMax.x + WallT, WallTop, DomainMax.z + WallT>
  texture { TileTexture } }
box { <DomainMin.x - WallT, DomainMin.y, DomainMin.z>, <DomainMin.x, WallTop, DomainMax.z>
  texture { TileTexture } }
box { <DomainMax.x, DomainMin.y, DomainMin.z>, <DomainMax.x + WallT, WallTop, DomainMax.z>
  texture { TileTexture } }
WaterObject()
