//! The clipmap mesh: one connected triangle mesh of concentric square rings whose cell size
//! doubles from ring to ring, built once on the CPU and placed around the camera by the vertex
//! shader (`surface.wgsl`, `place_vertex`), of which [`place_vertex`] is the CPU mirror.
//!
//! ## Layout
//!
//! Level 0 is a full square grid of `2b × 2b` cells of side `s₀` (`b` = [`ClipmapLayout::ring_cells`]).
//! Level `l ≥ 1` is a square ring of cells of side `s_l = s₀ 2^l`, from half-size `a = b/2 + 1`
//! to `b` cells. Between the outer row of level `l − 1` (half-size `b s_{l−1}`) and the inner row
//! of level `l` (half-size `a s_l = (b + 2) s_{l−1}`) a zipper strip of triangles joins the two
//! rows, so the mesh has no T-junctions and no cracks: every edge belongs to two triangles
//! except those of the outermost row.
//!
//! ## Placement, and why nothing swims
//!
//! A vertex of level `l` with local offset `p` is drawn at `round(c / s_l) s_l + p`, where `c` is
//! the camera's horizontal position: every vertex stays on its level's lattice `s_l ℤ²`, so
//! the surface sampled at the vertices does not slide as the camera moves. The origins of two
//! levels differ by at most `1.5 s_{l−1}` per axis, and the strip between them is
//! `2 s_{l−1}` wide when they coincide, so it stays at least `0.5 s_{l−1}` wide: no triangle
//! ever flips (the unit tests place the mesh at thousands of camera positions and check it).

use bevy::math::Vec2;

/// Shape of the clipmap: resolution near the camera, cells per ring, number of rings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipmapLayout {
    /// Cell side of the finest level s₀, m.
    pub base_spacing: f32,
    /// Half-size of every level in its own cells, b (even, ≥ 4).
    pub ring_cells: u32,
    /// Number of levels (1 = only the central grid).
    pub levels: u32,
}

impl ClipmapLayout {
    /// Inner half-size of a ring level in its own cells, a = b/2 + 1.
    pub fn inner_cells(&self) -> u32 {
        self.ring_cells / 2 + 1
    }

    /// Cell side of level `level`, m.
    pub fn spacing(&self, level: u32) -> f32 {
        self.base_spacing * (level as f32).exp2()
    }

    /// Half-size of the whole mesh, m (the distance it reaches from the camera along an axis).
    pub fn extent(&self) -> f32 {
        self.ring_cells as f32 * self.spacing(self.levels - 1)
    }
}

/// Vertices and triangles of a clipmap. A vertex is `[x, s_l, z]`: its offset from its level's
/// origin and, in the y component, its level's cell side, all in metres (the vertex shader
/// snaps with it; the mesh is never drawn without that shader).
#[derive(Clone, Debug, Default)]
pub struct ClipmapMesh {
    /// `[x, s_l, z]` per vertex, m.
    pub vertices: Vec<[f32; 3]>,
    /// Triangle list, counter-clockwise seen from above (+Y).
    pub indices: Vec<u32>,
}

/// Where the vertex shader draws a vertex for a camera at horizontal position `camera`: its
/// level's origin, snapped to the level's cell size, plus its offset (undisplaced, m).
pub fn place_vertex(vertex: [f32; 3], camera: Vec2) -> Vec2 {
    place_vertex_on(vertex, camera, Vec2::ZERO)
}

/// [`place_vertex`] on a lattice offset by `lattice` (m): positions relative to a placement's
/// anchor, whose ring offsets are [`crate::material::OceanPlacement::lattice_offsets`].
pub fn place_vertex_on(vertex: [f32; 3], camera: Vec2, lattice: Vec2) -> Vec2 {
    let spacing = vertex[1];
    let origin = (((camera - lattice) / spacing) + Vec2::splat(0.5)).floor() * spacing + lattice;
    origin + Vec2::new(vertex[0], vertex[2])
}

/// Builds the clipmap mesh of `layout` (`ring_cells` even and ≥ 4, `levels` ≥ 1; the caller
/// validates).
pub fn build_clipmap(layout: &ClipmapLayout) -> ClipmapMesh {
    let b = layout.ring_cells as i32;
    let a = layout.inner_cells() as i32;
    let mut mesh = ClipmapMesh::default();
    let mut index = std::collections::HashMap::new();
    let mut vertex = |mesh: &mut ClipmapMesh, level: u32, i: i32, j: i32| -> u32 {
        *index.entry((level, i, j)).or_insert_with(|| {
            let s = layout.spacing(level);
            mesh.vertices.push([i as f32 * s, s, j as f32 * s]);
            (mesh.vertices.len() - 1) as u32
        })
    };

    for level in 0..layout.levels {
        // The level's cells (for rings, those outside the inner square).
        for i in -b..b {
            for j in -b..b {
                let inner = level > 0 && (-a..a).contains(&i) && (-a..a).contains(&j);
                if inner {
                    continue;
                }
                let corners = [
                    vertex(&mut mesh, level, i, j),
                    vertex(&mut mesh, level, i + 1, j),
                    vertex(&mut mesh, level, i + 1, j + 1),
                    vertex(&mut mesh, level, i, j + 1),
                ];
                // Alternate diagonals so the grid has no preferred direction.
                let [c0, c1, c2, c3] = corners;
                if (i + j).rem_euclid(2) == 0 {
                    push_up_facing(&mut mesh, [c0, c1, c2]);
                    push_up_facing(&mut mesh, [c0, c2, c3]);
                } else {
                    push_up_facing(&mut mesh, [c0, c1, c3]);
                    push_up_facing(&mut mesh, [c1, c2, c3]);
                }
            }
        }
        if level == 0 {
            continue;
        }
        // Zipper between the outer row of the finer level and this level's inner row, one
        // side of the square at a time.
        let fine = square_loop(b);
        let coarse = square_loop(a);
        for side in 0..4 {
            let f = &fine[side];
            let c = &coarse[side];
            let (nf, nc) = (f.len() - 1, c.len() - 1);
            let (mut p, mut q) = (0, 0);
            while p < nf || q < nc {
                let advance_fine =
                    q == nc || (p < nf && (p + 1) as f64 / nf as f64 <= (q + 1) as f64 / nc as f64);
                let fp = vertex(&mut mesh, level - 1, f[p].0, f[p].1);
                let cq = vertex(&mut mesh, level, c[q].0, c[q].1);
                if advance_fine {
                    let fp1 = vertex(&mut mesh, level - 1, f[p + 1].0, f[p + 1].1);
                    push_up_facing(&mut mesh, [fp, fp1, cq]);
                    p += 1;
                } else {
                    let cq1 = vertex(&mut mesh, level, c[q + 1].0, c[q + 1].1);
                    push_up_facing(&mut mesh, [fp, cq1, cq]);
                    q += 1;
                }
            }
        }
    }
    mesh
}

/// The four sides of the square of half-size `h` cells, each from corner to corner (2h + 1
/// lattice points), walking around the square.
fn square_loop(h: i32) -> [Vec<(i32, i32)>; 4] {
    [
        (-h..=h).map(|i| (i, -h)).collect(),
        (-h..=h).map(|j| (h, j)).collect(),
        (-h..=h).rev().map(|i| (i, h)).collect(),
        (-h..=h).rev().map(|j| (-h, j)).collect(),
    ]
}

/// Twice the signed area of a triangle seen from above: positive when counter-clockwise seen
/// from +Y (its normal points up).
pub fn up_area(p0: Vec2, p1: Vec2, p2: Vec2) -> f32 {
    let (u, v) = (p1 - p0, p2 - p0);
    u.y * v.x - u.x * v.y
}

fn push_up_facing(mesh: &mut ClipmapMesh, mut triangle: [u32; 3]) {
    let at = |i: u32| place_vertex(mesh.vertices[i as usize], Vec2::ZERO);
    if up_area(at(triangle[0]), at(triangle[1]), at(triangle[2])) < 0.0 {
        triangle.swap(1, 2);
    }
    mesh.indices.extend(triangle);
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    fn layouts() -> [ClipmapLayout; 3] {
        [
            ClipmapLayout {
                base_spacing: 0.25,
                ring_cells: 8,
                levels: 5,
            },
            ClipmapLayout {
                base_spacing: 1.0,
                ring_cells: 32,
                levels: 4,
            },
            ClipmapLayout {
                base_spacing: 0.1,
                ring_cells: 4,
                levels: 8,
            },
        ]
    }

    /// A deterministic sequence of camera positions: random, and exactly on snapping
    /// boundaries of every level (the worst cases).
    fn cameras(layout: &ClipmapLayout) -> Vec<Vec2> {
        let mut state = 0x9e37_79b9_u32;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state as f32 / u32::MAX as f32
        };
        let mut out = Vec::new();
        for _ in 0..2000 {
            let r = 4.0 * layout.spacing(layout.levels - 1);
            out.push(Vec2::new((next() - 0.5) * r, (next() - 0.5) * r));
        }
        for level in 0..layout.levels {
            let s = layout.spacing(level);
            for k in -3..=3 {
                for e in [-1e-3, 0.0, 1e-3] {
                    let x = (k as f32 + 0.5) * s + e * s;
                    out.push(Vec2::new(x, -x));
                    out.push(Vec2::new(x, 0.37 * s));
                }
            }
        }
        out
    }

    #[test]
    fn no_triangle_flips_or_degenerates_anywhere_the_camera_goes() {
        for layout in layouts() {
            let mesh = build_clipmap(&layout);
            for camera in cameras(&layout) {
                let placed: Vec<Vec2> = mesh
                    .vertices
                    .iter()
                    .map(|&v| place_vertex(v, camera))
                    .collect();
                for (t, tri) in mesh.indices.chunks(3).enumerate() {
                    let [p0, p1, p2] = [0, 1, 2].map(|k| placed[tri[k] as usize]);
                    let area = up_area(p0, p1, p2);
                    // The strips narrow to half a cell at worst: areas stay a good fraction of
                    // the smallest cell of the triangle's levels.
                    let s = tri
                        .iter()
                        .map(|&i| mesh.vertices[i as usize][1])
                        .fold(f32::INFINITY, f32::min);
                    assert!(
                        area > 0.1 * s * s,
                        "{layout:?}: triangle {t} (cell {s} m) has area {area} at camera {camera}"
                    );
                }
            }
        }
    }

    #[test]
    fn mesh_is_watertight_with_one_outer_boundary() {
        for layout in layouts() {
            let mesh = build_clipmap(&layout);
            let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
            for tri in mesh.indices.chunks(3) {
                for k in 0..3 {
                    let (a, b) = (tri[k], tri[(k + 1) % 3]);
                    *edges.entry((a.min(b), a.max(b))).or_default() += 1;
                }
            }
            let boundary: Vec<_> = edges.iter().filter(|(_, n)| **n == 1).collect();
            assert!(
                edges.values().all(|&n| n <= 2),
                "{layout:?}: an edge has 3 triangles"
            );
            // The only boundary is the outer square of the last level: 8b edges.
            assert_eq!(boundary.len(), 8 * layout.ring_cells as usize, "{layout:?}");
            let extent = layout.extent();
            for ((a, b), _) in boundary {
                for v in [a, b] {
                    let p = mesh.vertices[*v as usize];
                    let outer = p[0].abs().max(p[2].abs());
                    assert!((outer - extent).abs() < 1e-3 * extent, "{layout:?}: {p:?}");
                }
            }
        }
    }

    #[test]
    fn vertices_stay_on_their_levels_lattice_so_the_surface_does_not_swim() {
        let layout = layouts()[0];
        let mesh = build_clipmap(&layout);
        for camera in cameras(&layout).into_iter().take(200) {
            for &v in &mesh.vertices {
                let s = v[1];
                let p = place_vertex(v, camera) / s;
                assert!(
                    (p - p.round()).abs().max_element() < 1e-3,
                    "{v:?} at {camera}"
                );
                // And near the camera: within the level's half-cell snap.
                let origin = place_vertex([0.0, s, 0.0], camera);
                assert!((origin - camera).abs().max_element() <= 0.5 * s + 1e-4);
            }
        }
    }

    #[test]
    fn vertex_count_of_the_default_layout() {
        let layout = ClipmapLayout {
            base_spacing: 0.25,
            ring_cells: 32,
            levels: 18,
        };
        let mesh = build_clipmap(&layout);
        assert_eq!(mesh.vertices.len(), 65 * 65 + 17 * (65 * 65 - 33 * 33));
        assert!(layout.extent() > 1.0e6);
    }
}
