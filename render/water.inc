// pcsph: water material and shared scene helpers for the shot templates (POV-Ray 3.7).
// Expects the header that `pcsph` writes into pov/scene.pov (DomainMin, DomainMax, Spacing,
// Frame, FrameInc, ...). Coordinates are POV-Ray's: y up (simulation z), see export/pov.rs.
// Any #declare below can be set before `#include "water.inc"` to override it.

#declare DomainSize = DomainMax - DomainMin;
#declare DomainCenter = (DomainMin + DomainMax) / 2;
#declare DomainExtent = max(DomainSize.x, max(DomainSize.y, DomainSize.z));

// Water: clear, refracting (ior 1.33), Fresnel reflection, a sharp specular highlight, and a
// blue-green absorption over WaterFade: 10 particle spacings by default, so a flow a few
// particles deep is tinted but shows the floor through it, and a deep column reads as blue.
#ifndef (WaterFade) #declare WaterFade = 10 * Spacing; #end
#ifndef (WaterColour) #declare WaterColour = <0.03, 0.32, 0.52>; #end
#declare WaterMaterial = material {
  texture {
    pigment { rgbf <0.90, 0.96, 1.0, 0.94> }
    finish {
      ambient 0 diffuse 0.06
      specular 0.7 roughness 0.002
      reflection { 0.04, 1.0 fresnel on metallic 0 }
      conserve_energy
    }
  }
  interior {
    ior 1.33
    fade_distance WaterFade
    fade_power 1001
    fade_colour WaterColour
  }
}

// Foam and spray (`Foam`, when the frame has foam_speed on): white, matte, a little translucent.
#declare FoamTexture = texture {
  pigment { rgbt <0.97, 0.98, 1.0, 0.15> }
  finish { ambient 0.25 diffuse 0.75 specular 0.1 }
}

#macro WaterObject()
  object { Fluid material { WaterMaterial } }
  #ifdef (Foam)
    object { Foam texture { FoamTexture } no_shadow }
  #end
#end

// Ground: a light sandstone with a faint grain, so water reads as blue against it and its
// refraction shows.
#declare GroundTexture = texture {
  pigment {
    granite scale 0.04 * DomainExtent
    colour_map { [0 rgb <0.80, 0.72, 0.60>] [1 rgb <0.70, 0.62, 0.50>] }
  }
  finish { ambient 0.05 diffuse 0.8 }
}

// A tank's floor and walls: pale tiles of TileSize (default 0.1 m) with grey joints, whose
// lines bend under the water.
#ifndef (TileSize) #declare TileSize = 0.1; #end
#declare TileTexture = texture {
  pigment {
    brick rgb <0.45, 0.47, 0.50>, rgb <0.88, 0.88, 0.85>
    brick_size <1, 1, 1> * TileSize mortar 0.04 * TileSize
  }
  finish { ambient 0.05 diffuse 0.8 specular 0.05 }
}

#macro Terrain_or_Floor()
  #ifdef (Terrain)
    object { Terrain texture { GroundTexture } }
  #else
    plane { y, DomainMin.y texture { GroundTexture } }
  #end
  #ifdef (Obstacles)
    object { Obstacles texture { pigment { rgb <0.62, 0.60, 0.58> } finish { diffuse 0.8 } } }
  #end
#end

// Soft light (no jitter, so that a frame renders the same on any machine and thread count): a sky dome, a sun with an area light of SunSoftness × the domain (soft shadow
// edges; 0 gives the old point sun) and a dim shadowless fill from the opposite side.
#ifndef (SunSoftness) #declare SunSoftness = 0.15; #end
#macro SkyAndSun(SunDir)
  background { rgb <0.55, 0.70, 0.90> }
  sky_sphere { pigment { gradient y color_map { [0 rgb <0.85, 0.90, 0.97>] [1 rgb <0.35, 0.55, 0.85>] } } }
  #local SunPos = DomainCenter + vnormalize(SunDir) * 10 * DomainExtent;
  #local Side = vnormalize(vcross(SunDir, <0, 1, 0>) + <1e-6, 0, 0>);
  #local Up = vnormalize(vcross(Side, SunDir));
  light_source { SunPos rgb <1.0, 0.97, 0.92>
    #if (SunSoftness > 0)
      area_light Side * SunSoftness * 10 * DomainExtent, Up * SunSoftness * 10 * DomainExtent, 4, 4
      adaptive 1 circular orient
    #end
  }
  light_source { DomainCenter + <-3, 4, -5> * DomainExtent rgb 0.30 shadowless }
#end
