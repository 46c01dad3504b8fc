//! Obstacles of any shape: a closed polygon (2D) or the solid a closed STL surface
//! bounds (3D), with the exact inside test and the distance to the boundary that the
//! voxelisation into dummy layers needs.

use std::path::Path;

/// A solid region of space.
#[derive(Debug, Clone, PartialEq)]
pub enum Solid {
    /// A closed polygon in the x–y plane (m), the last vertex joined to the first.
    Polygon(Vec<[f64; 2]>),
    /// A closed triangle surface (m): the solid is what it bounds.
    Mesh(Vec<[[f64; 3]; 3]>),
}

/// A fixed ray direction for the crossing count: no shipped mesh has an edge or face
/// along it, so no ray from a lattice point grazes one.
const RAY: [f64; 3] = [0.577_215_664_9, 0.276_393_202_2, 0.768_245_917_7];

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Distance from `p` to the segment a–b.
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let s = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((p[0] - a[0] - s * dx).powi(2) + (p[1] - a[1] - s * dy).powi(2)).sqrt()
}

/// Distance from `p` to the triangle t (Ericson, Real-Time Collision Detection,
/// §5.1.5: the closest point by Voronoi regions).
fn triangle_distance(p: [f64; 3], t: &[[f64; 3]; 3]) -> f64 {
    let [a, b, c] = *t;
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    let at = |q: [f64; 3]| dot(sub(p, q), sub(p, q)).sqrt();
    let lerp =
        |o: [f64; 3], d: [f64; 3], s: f64| [o[0] + s * d[0], o[1] + s * d[1], o[2] + s * d[2]];
    if d1 <= 0.0 && d2 <= 0.0 {
        return at(a);
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return at(b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return at(lerp(a, ab, d1 / (d1 - d3)));
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return at(c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return at(lerp(a, ac, d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return at(lerp(b, sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let den = 1.0 / (va + vb + vc);
    let (v, w) = (vb * den, vc * den);
    at([
        a[0] + ab[0] * v + ac[0] * w,
        a[1] + ab[1] * v + ac[1] * w,
        a[2] + ab[2] * v + ac[2] * w,
    ])
}

/// Whether the ray p + s·RAY (s > 0) crosses the triangle (Möller & Trumbore 1997).
fn ray_crosses(p: [f64; 3], t: &[[f64; 3]; 3]) -> bool {
    let (e1, e2) = (sub(t[1], t[0]), sub(t[2], t[0]));
    let h = cross(RAY, e2);
    let a = dot(e1, h);
    if a.abs() < 1e-300 {
        return false;
    }
    let f = 1.0 / a;
    let s = sub(p, t[0]);
    let u = f * dot(s, h);
    if !(0.0..=1.0).contains(&u) {
        return false;
    }
    let q = cross(s, e1);
    let v = f * dot(RAY, q);
    if v < 0.0 || u + v > 1.0 {
        return false;
    }
    f * dot(e2, q) > 0.0
}

impl Solid {
    /// Read an STL file (ASCII or binary), in metres.
    pub fn read_stl(path: &Path) -> Result<Self, String> {
        let mut f = std::fs::File::open(path).map_err(|e| format!("cannot open: {e}"))?;
        let mesh = stl_io::read_stl(&mut f).map_err(|e| format!("not a readable STL file: {e}"))?;
        let v = |i: usize| {
            let p = mesh.vertices[i];
            [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]
        };
        let tris: Vec<[[f64; 3]; 3]> = mesh
            .faces
            .iter()
            .map(|f| [v(f.vertices[0]), v(f.vertices[1]), v(f.vertices[2])])
            .collect();
        if tris.len() < 4 {
            return Err(format!("{} triangles cannot close a solid", tris.len()));
        }
        // Closed: every edge is shared by exactly two triangles (by vertex index).
        let mut edges = std::collections::HashMap::<(usize, usize), u32>::new();
        for f in &mesh.faces {
            for k in 0..3 {
                let (a, b) = (f.vertices[k], f.vertices[(k + 1) % 3]);
                *edges.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        if let Some(((a, b), n)) = edges.iter().find(|(_, n)| **n != 2) {
            return Err(format!(
                "the surface is not closed: the edge {:?}–{:?} belongs to {n} triangles",
                v(*a),
                v(*b)
            ));
        }
        Ok(Solid::Mesh(tris))
    }

    /// Lower and upper corners of the bounding box (m; z = 0 for a polygon).
    pub fn bbox(&self) -> ([f64; 3], [f64; 3]) {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        let mut add = |p: [f64; 3]| {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        };
        match self {
            Solid::Polygon(v) => v.iter().for_each(|p| add([p[0], p[1], 0.0])),
            Solid::Mesh(t) => t.iter().flatten().for_each(|p| add(*p)),
        }
        (lo, hi)
    }

    /// Whether `p` lies inside: the crossing number of a ray, exact for points off the
    /// boundary (a lattice point on it is taken as either).
    pub fn contains(&self, p: [f64; 3]) -> bool {
        match self {
            Solid::Polygon(v) => {
                let mut inside = false;
                let n = v.len();
                for i in 0..n {
                    let (a, b) = (v[i], v[(i + 1) % n]);
                    if (a[1] > p[1]) != (b[1] > p[1]) {
                        let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                        if p[0] < x {
                            inside = !inside;
                        }
                    }
                }
                inside
            }
            Solid::Mesh(t) => t.iter().filter(|t| ray_crosses(p, t)).count() % 2 == 1,
        }
    }

    /// Distance from `p` to the boundary (m).
    pub fn boundary_distance(&self, p: [f64; 3]) -> f64 {
        match self {
            Solid::Polygon(v) => {
                let n = v.len();
                (0..n)
                    .map(|i| segment_distance([p[0], p[1]], v[i], v[(i + 1) % n]))
                    .fold(f64::INFINITY, f64::min)
            }
            Solid::Mesh(t) => t
                .iter()
                .map(|t| triangle_distance(p, t))
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// The area (2D, m²) or volume (3D, m³) enclosed.
    pub fn measure(&self) -> f64 {
        match self {
            Solid::Polygon(v) => {
                let n = v.len();
                0.5 * (0..n)
                    .map(|i| v[i][0] * v[(i + 1) % n][1] - v[(i + 1) % n][0] * v[i][1])
                    .sum::<f64>()
                    .abs()
            }
            Solid::Mesh(t) => {
                (t.iter().map(|t| dot(t[0], cross(t[1], t[2]))).sum::<f64>() / 6.0).abs()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube(a: f64) -> Solid {
        // 12 triangles of the cube [0, a]³.
        let c = |i: usize| {
            [
                a * (i & 1) as f64,
                a * ((i >> 1) & 1) as f64,
                a * ((i >> 2) & 1) as f64,
            ]
        };
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let mut t = vec![];
        for q in quads {
            t.push([c(q[0]), c(q[1]), c(q[2])]);
            t.push([c(q[0]), c(q[2]), c(q[3])]);
        }
        Solid::Mesh(t)
    }

    #[test]
    fn inside_distance_and_measure() {
        let wedge = Solid::Polygon(vec![[0.2, 0.0], [0.8, 0.0], [0.8, 0.3]]);
        assert!((wedge.measure() - 0.09).abs() < 1e-15);
        assert!(wedge.contains([0.7, 0.1, 0.0]));
        assert!(!wedge.contains([0.3, 0.2, 0.0]));
        assert!((wedge.boundary_distance([0.8, 0.5, 0.0]) - 0.2).abs() < 1e-15);
        let c = cube(0.1);
        assert!((c.measure() - 1e-3).abs() < 1e-15);
        assert!(c.contains([0.05, 0.05, 0.05]) && c.contains([0.0125, 0.0875, 0.0125]));
        assert!(!c.contains([0.15, 0.05, 0.05]) && !c.contains([0.05, -0.01, 0.05]));
        assert!((c.boundary_distance([0.05, 0.05, 0.03]) - 0.03).abs() < 1e-15);
        assert!((c.boundary_distance([0.2, 0.05, 0.05]) - 0.1).abs() < 1e-15);
        let corner = c.boundary_distance([0.2, 0.2, 0.2]);
        assert!((corner - 0.1 * 3f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn open_or_unreadable_meshes_are_errors() {
        let dir = std::env::temp_dir().join(format!("isph-shape-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("open.stl");
        std::fs::write(
            &path,
            "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid x\n",
        )
        .unwrap();
        assert!(Solid::read_stl(&path).unwrap_err().contains("cannot close"));
        assert!(Solid::read_stl(&dir.join("missing.stl"))
            .unwrap_err()
            .contains("cannot open"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
