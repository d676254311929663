//! Obstacle meshes (OBJ, STL, PLY) and their signed distance.
