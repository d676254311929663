//! Mesh health: boundary and non-manifold edges, inconsistent winding, unreferenced and
//! degenerate elements, and the enclosed volume.

use std::collections::HashMap;

use super::mesh_io::RawMesh;

/// What [`check`] found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshReport {
    /// Vertices and triangles.
    pub vertices: usize,
    /// Triangles.
    pub triangles: usize,
    /// Edges used by exactly one triangle (holes).
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// Interior edges whose two triangles traverse them in the same direction.
    pub inconsistent_edges: usize,
    /// Vertices no triangle uses.
    pub unreferenced_vertices: usize,
    /// Triangles with (near) zero area or a repeated vertex.
    pub degenerate_triangles: usize,
    /// Signed enclosed volume (positive when normals point outward; meaningful only if closed).
    pub volume: f64,
}

impl MeshReport {
    /// Closed, manifold and consistently wound.
    pub fn is_watertight(&self) -> bool {
        self.boundary_edges == 0 && self.non_manifold_edges == 0 && self.inconsistent_edges == 0
    }
}

/// Inspect a mesh. Vertices at identical positions count as the same vertex (STL soups).
pub fn check(m: &RawMesh) -> MeshReport {
    // Weld by exact position so triangle soups are judged by their geometry.
    let mut id: HashMap<[u32; 3], u32> = HashMap::new();
    let weld: Vec<u32> = m
        .vertices
        .iter()
        .map(|v| {
            let k = [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
            let n = id.len() as u32;
            *id.entry(k).or_insert(n)
        })
        .collect();
    let mut used = vec![false; m.vertices.len()];
    // Undirected edge → (count, sum of directions +1 / −1).
    let mut edges: HashMap<(u32, u32), (u32, i32)> = HashMap::new();
    let mut rep = MeshReport {
        vertices: m.vertices.len(),
        triangles: m.triangles.len(),
        ..Default::default()
    };
    let mut vol = 0.0f64;
    for t in &m.triangles {
        for &i in t {
            used[i as usize] = true;
        }
        let [a, b, c] = t.map(|i| m.vertices[i as usize].as_dvec3());
        vol += a.dot(b.cross(c)) / 6.0;
        let area2 = (b - a).cross(c - a).length();
        let w = t.map(|i| weld[i as usize]);
        if area2 <= 1e-12 * (b - a).length_squared().max(1e-30)
            || w[0] == w[1]
            || w[1] == w[2]
            || w[0] == w[2]
        {
            rep.degenerate_triangles += 1;
        }
        for k in 0..3 {
            let (p, q) = (w[k], w[(k + 1) % 3]);
            if p == q {
                continue;
            }
            let (key, dir) = if p < q { ((p, q), 1) } else { ((q, p), -1) };
            let e = edges.entry(key).or_insert((0, 0));
            e.0 += 1;
            e.1 += dir;
        }
    }
    for (n, s) in edges.values() {
        match n {
            1 => rep.boundary_edges += 1,
            2 if *s != 0 => rep.inconsistent_edges += 1,
            2 => {}
            _ => rep.non_manifold_edges += 1,
        }
    }
    rep.unreferenced_vertices = used.iter().filter(|u| !**u).count();
    rep.volume = vol;
    rep
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn tetra() -> RawMesh {
        RawMesh {
            vertices: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z, Vec3::splat(9.0)],
            triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        }
    }

    #[test]
    fn tetra_is_closed_and_positive() {
        let r = check(&tetra());
        assert!(r.is_watertight(), "{r:?}");
        assert!((r.volume - 1.0 / 6.0).abs() < 1e-9);
        assert_eq!(r.unreferenced_vertices, 1);
    }

    #[test]
    fn holes_and_flips() {
        let mut m = tetra();
        m.triangles.pop();
        let r = check(&m);
        assert_eq!(r.boundary_edges, 3);
        let mut m = tetra();
        m.triangles[0] = [0, 1, 2];
        let r = check(&m);
        assert_eq!((r.boundary_edges, r.inconsistent_edges), (0, 3));
    }
}
