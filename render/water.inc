// pcsph: water material and shared scene helpers for the shot templates (POV-Ray 3.7).
// Expects the header that `pcsph` writes into pov/scene.pov (DomainMin, DomainMax, Spacing,
// Frame, FrameInc, ...). Coordinates are POV-Ray's: y up (simulation z), see export/pov.rs.

#declare DomainSize = DomainMax - DomainMin;
#declare DomainCenter = (DomainMin + DomainMax) / 2;
#declare DomainExtent = max(DomainSize.x, max(DomainSize.y, DomainSize.z));

// Water: clear, refracting (ior 1.33), Fresnel reflection, blue-green absorption over a
// distance tied to the domain size, a sharp specular highlight.
#ifndef (WaterFade) #declare WaterFade = 0.25 * DomainExtent; #end
#declare WaterMaterial = material {
  texture {
    pigment { rgbf <0.92, 0.97, 1.0, 0.96> }
    finish {
      ambient 0 diffuse 0.04
      specular 0.8 roughness 0.0015
      reflection { 0.03, 1.0 fresnel on metallic 0 }
      conserve_energy
    }
  }
  interior {
    ior 1.33
    fade_distance WaterFade
    fade_power 1001
    fade_colour <0.05, 0.45, 0.75>
  }
}

#macro WaterObject()
  object { Fluid material { WaterMaterial } }
#end

// Ground texture: a light sandstone, so water reads as blue against it.
#declare GroundTexture = texture {
  pigment { rgb <0.78, 0.70, 0.58> }
  finish { ambient 0.05 diffuse 0.8 }
}

#macro Terrain_or_Floor()
  #ifdef (Terrain)
    object { Terrain texture { GroundTexture } }
  #else
    plane { y, DomainMin.y texture { GroundTexture } }
  #end
  #ifdef (Obstacles)
    object { Obstacles texture { pigment { rgb <0.75, 0.75, 0.78> } finish { diffuse 0.8 } } }
  #end
#end

#macro SkyAndSun(SunDir)
  background { rgb <0.55, 0.70, 0.90> }
  sky_sphere { pigment { gradient y color_map { [0 rgb <0.85, 0.90, 0.97>] [1 rgb <0.35, 0.55, 0.85>] } } }
  light_source { DomainCenter + vnormalize(SunDir) * 10 * DomainExtent rgb <1.0, 0.97, 0.92> }
  light_source { DomainCenter + <-3, 4, -5> * DomainExtent rgb 0.25 shadowless }
#end
