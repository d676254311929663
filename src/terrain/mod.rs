//! DEM readers and heightmap operations (ESRI ASCII, SRTM .hgt, GeoTIFF, 16-bit PNG).
