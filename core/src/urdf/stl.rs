//! STL meshes, binary and ASCII: only the triangle vertices are read (the stored normals are
//! recomputed from the vertices, since many exporters write zeros there).

use crate::math::{Point3, Real, Vec3};
use alloc::collections::BTreeMap;
use alloc::format;
use alloc::string::{String, ToString};
use alloc::vec::Vec;

/// A triangle mesh reduced to what a convex hull needs.
#[derive(Debug, Clone, Default)]
pub struct Mesh {
    /// The distinct vertices.
    pub vertices: Vec<Point3>,
    /// One (unnormalized) normal per non-degenerate triangle, from its vertex order.
    pub normals: Vec<Vec3>,
    /// The number of triangles in the file.
    pub triangles: usize,
    /// Every triangle of the file as indices into `vertices` (degenerate ones included).
    pub indices: Vec<[u32; 3]>,
}

/// Parses an STL file's bytes (binary when the size matches the triangle count in the header,
/// ASCII when the text starts with `solid`), scaling every coordinate by `scale`. The error is a
/// message without the file name (the caller adds it).
pub fn parse_stl(bytes: &[u8], scale: Vec3) -> Result<Mesh, String> {
    let binary = bytes.len() >= 84 && {
        let n = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        n.checked_mul(50).and_then(|b| b.checked_add(84)) == Some(bytes.len())
    };
    let tris = if binary {
        parse_binary(bytes)?
    } else {
        let text = core::str::from_utf8(bytes).map_err(|_| {
            "neither a binary STL (size does not match its triangle count) nor ASCII text"
                .to_string()
        })?;
        if !text.trim_start().starts_with("solid") {
            return Err("not an STL file: ASCII STL must start with `solid`, and the size does not match a binary STL".into());
        }
        parse_ascii(text)?
    };
    if tris.is_empty() {
        return Err("the mesh has no triangles".into());
    }
    let mut mesh = Mesh {
        triangles: tris.len(),
        ..Mesh::default()
    };
    let mut seen = BTreeMap::new();
    for t in &tris {
        let p = t.map(|v| Point3::new(v[0] * scale.x, v[1] * scale.y, v[2] * scale.z));
        let mut idx = [0u32; 3];
        for (k, v) in p.iter().enumerate() {
            if !v.coords.iter().all(|c| c.is_finite()) {
                return Err("a vertex coordinate is not finite".into());
            }
            let next = mesh.vertices.len() as u32;
            idx[k] = *seen
                .entry([v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
                .or_insert(next);
            if idx[k] == next {
                mesh.vertices.push(*v);
            }
        }
        mesh.indices.push(idx);
        let n = (p[1] - p[0]).cross(&(p[2] - p[0]));
        if n.norm() > 0.0 {
            mesh.normals.push(n);
        }
    }
    Ok(mesh)
}

fn parse_binary(b: &[u8]) -> Result<Vec<[[Real; 3]; 3]>, String> {
    let n = u32::from_le_bytes([b[80], b[81], b[82], b[83]]) as usize;
    let mut out = Vec::with_capacity(n);
    for t in 0..n {
        let rec = &b[84 + 50 * t..84 + 50 * t + 50];
        let f = |k: usize| {
            let o = 12 + 4 * k;
            f32::from_le_bytes([rec[o], rec[o + 1], rec[o + 2], rec[o + 3]]) as Real
        };
        out.push([[f(0), f(1), f(2)], [f(3), f(4), f(5)], [f(6), f(7), f(8)]]);
    }
    Ok(out)
}

fn parse_ascii(text: &str) -> Result<Vec<[[Real; 3]; 3]>, String> {
    let mut out = Vec::new();
    let mut cur: Vec<[Real; 3]> = Vec::new();
    let mut tokens = text.split_ascii_whitespace();
    let mut facet = 0usize;
    while let Some(tok) = tokens.next() {
        match tok {
            "vertex" => {
                let mut v = [0.0; 3];
                for c in &mut v {
                    let s = tokens
                        .next()
                        .ok_or_else(|| format!("facet {facet}: truncated vertex"))?;
                    *c = s
                        .parse::<Real>()
                        .map_err(|_| format!("facet {facet}: bad number `{s}`"))?;
                }
                cur.push(v);
            }
            "endloop" => {
                if cur.len() != 3 {
                    return Err(format!("facet {facet}: {} vertices, expected 3", cur.len()));
                }
                out.push([cur[0], cur[1], cur[2]]);
                cur.clear();
                facet += 1;
            }
            _ => {}
        }
    }
    if !cur.is_empty() {
        return Err(format!("facet {facet}: not closed by `endloop`"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_and_binary_agree() {
        let ascii = "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n";
        let a = parse_stl(ascii.as_bytes(), Vec3::new(2.0, 2.0, 2.0)).unwrap();
        let mut bin = alloc::vec![0u8; 80];
        bin.extend_from_slice(&1u32.to_le_bytes());
        for v in [
            0.0f32, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0,
        ] {
            bin.extend_from_slice(&v.to_le_bytes());
        }
        bin.extend_from_slice(&[0, 0]);
        let b = parse_stl(&bin, Vec3::new(2.0, 2.0, 2.0)).unwrap();
        assert_eq!(a.vertices, b.vertices);
        assert_eq!(a.vertices[1], Point3::new(2.0, 0.0, 0.0));
        assert_eq!(a.normals.len(), 1);
    }

    #[test]
    fn bad_files_are_errors() {
        assert!(parse_stl(b"hello", Vec3::repeat(1.0)).is_err());
        assert!(
            parse_stl(
                b"solid x\nfacet\nouter loop\nvertex 0 0 zz\n",
                Vec3::repeat(1.0)
            )
            .is_err()
        );
        assert!(parse_stl(b"solid x\nendsolid x\n", Vec3::repeat(1.0)).is_err());
        assert!(
            parse_stl(
                b"solid x\nouter loop\nvertex 0 0 0\nendloop\n",
                Vec3::repeat(1.0)
            )
            .is_err()
        );
    }
}
