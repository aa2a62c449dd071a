//! Mesh import: STL (ASCII and binary) and OBJ forms, welding, and errors that name the
//! file, the line and the problem; garbage input never panics.

use impact_dem::trimesh::{MeshError, TriMesh};
use nalgebra::Vector3;

mod shapes;

/// Unit-cube corners (bit 0 = x, bit 1 = y, bit 2 = z) scaled and shifted, and its 12
/// outward (counter-clockwise from outside) triangles.
fn cube() -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    shapes::box_corners_and_triangles(2.25, 1.5, 1.0, Vector3::new(0.5, 0.0, -1.0))
}

fn ascii_stl(v: &[Vector3<f64>], t: &[[u32; 3]]) -> String {
    let mut s = String::from("solid cube\n");
    for tri in t {
        s += "  facet normal 0 0 0\n    outer loop\n";
        for &i in tri {
            let p = v[i as usize];
            s += &format!("      vertex {} {} {}\n", p.x, p.y, p.z);
        }
        s += "    endloop\n  endfacet\n";
    }
    s + "endsolid cube\n"
}

fn binary_stl(v: &[Vector3<f64>], t: &[[u32; 3]]) -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend_from_slice(&(t.len() as u32).to_le_bytes());
    for tri in t {
        b.extend_from_slice(&[0u8; 12]);
        for &i in tri {
            for x in v[i as usize].iter() {
                b.extend_from_slice(&(*x as f32).to_le_bytes());
            }
        }
        b.extend_from_slice(&[0u8; 2]);
    }
    b
}

/// ASCII and binary STL of the same cube (coordinates exact in f32) give identical welded
/// meshes: 8 vertices, the same 12 triangles, the same vertices bit for bit.
#[test]
fn ascii_and_binary_stl_read_identically() {
    let (v, t) = cube();
    let a = TriMesh::parse_stl(ascii_stl(&v, &t).as_bytes(), "cube_ascii.stl").unwrap();
    let b = TriMesh::parse_stl(&binary_stl(&v, &t), "cube_binary.stl").unwrap();
    assert_eq!(a.vertices().len(), 8);
    assert_eq!(a.vertices(), b.vertices());
    assert_eq!(a.triangles(), b.triangles());
    assert_eq!(a.triangles().len(), 12);
    // Welding preserved the geometry: each triangle's corners are the original ones.
    for (tri, orig) in a.triangles().iter().zip(&t) {
        for k in 0..3 {
            assert_eq!(a.vertices()[tri[k] as usize], v[orig[k] as usize]);
        }
    }
    a.check_closed().unwrap();
    // Reading from disk picks the format by extension and gives the same mesh.
    let dir = std::env::temp_dir().join(format!("impact-trimesh-io-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("cube.STL");
    std::fs::write(&p, binary_stl(&v, &t)).unwrap();
    let c = TriMesh::read(&p).unwrap();
    assert_eq!(c.vertices(), a.vertices());
    std::fs::remove_dir_all(&dir).ok();
}

/// OBJ forms: quads and polygons fan-triangulated, negative (relative) indices, `v/vt/vn`,
/// `v//vn`, `v/vt`, comments, extra statements; duplicated vertices welded.
#[test]
fn obj_forms_and_welding() {
    let text = "\
# a cube with every vertex written three times (24 v lines)
mtllib x.mtl
o cube
v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1
v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1
vt 0 0\nvn 0 0 1
v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\nv 1 1 1
usemtl rock
s off
f 1 3 4 2
f 13/1/1 14/1/1 16/1/1 15/1/1
f 1//1 2//1 6//1 5//1 # comment after a face
f -24/1 -20/1 -18/1 -22/1
f 3 7 -1 4
f 2 4 8 6
";
    let m = TriMesh::parse_obj(text.as_bytes(), "cube.obj").unwrap();
    assert_eq!(m.triangles().len(), 12);
    m.check_closed().unwrap();
    // 24 vertex lines weld to the 8 distinct corners.
    let used: std::collections::BTreeSet<u32> = m.triangles().iter().flatten().copied().collect();
    assert_eq!(used.len(), 8);
    assert!((m.signed_volume() - 1.0).abs() < 1e-14);
    // A pentagon becomes three triangles.
    let p = TriMesh::parse_obj(b"v 0 0 0\nv 1 0 0\nv 1.5 1 0\nv 0.5 2 0\nv -0.5 1 0\nf 1 2 3 4 5\n", "p.obj").unwrap();
    assert_eq!(p.triangles().len(), 3);
}

fn obj_err(text: &str) -> MeshError {
    TriMesh::parse_obj(text.as_bytes(), "bad.obj").unwrap_err()
}

/// Bad inputs give errors naming the file, the line and the problem.
#[test]
fn bad_inputs_report_file_line_and_problem() {
    let e = TriMesh::read("/nonexistent/dir/rock.obj").unwrap_err();
    assert!(matches!(e, MeshError::Io { .. }));
    assert!(e.to_string().contains("/nonexistent/dir/rock.obj"), "{e}");

    let e = obj_err("v 0 0 0\nv 1 0 0\nv 1 zz 0\nf 1 2 3\n");
    assert!(matches!(e, MeshError::Syntax { line: 3, .. }), "{e:?}");
    assert!(e.to_string().starts_with("bad.obj:3:") && e.to_string().contains("zz"), "{e}");

    let e = obj_err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 5\n");
    assert!(matches!(e, MeshError::IndexOutOfRange { line: 4, index: 5, count: 3, .. }), "{e:?}");
    let e = obj_err("v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf -4 1 2\n");
    assert!(matches!(e, MeshError::IndexOutOfRange { line: 5, index: -4, .. }), "{e:?}");
    let e = obj_err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    assert!(matches!(e, MeshError::IndexOutOfRange { line: 4, index: 0, .. }), "{e:?}");
    let e = obj_err("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 2\n");
    assert!(matches!(&e, MeshError::DegenerateFace { location, .. } if location == "5"), "{e:?}");
    assert!(e.to_string().starts_with("bad.obj:5: degenerate"), "{e}");
    let e = obj_err("v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"); // collinear
    assert!(matches!(e, MeshError::DegenerateFace { .. }), "{e:?}");
    let e = obj_err("v 0 0 0\nv 1 0 0\nf 1 2\n");
    assert!(matches!(e, MeshError::Syntax { line: 3, .. }), "{e:?}");
    assert!(matches!(obj_err("v 1 2 3\n"), MeshError::Empty { .. }));
    let e = obj_err("v 1 2 inf\n");
    assert!(matches!(e, MeshError::Syntax { line: 1, .. }), "{e:?}");

    let (v, t) = cube();
    let good = ascii_stl(&v, &t);
    let mut lines: Vec<String> = good.lines().map(String::from).collect();
    lines[4] = "      vertex 1 2 three".into();
    let e = TriMesh::parse_stl(lines.join("\n").as_bytes(), "bad.stl").unwrap_err();
    assert!(matches!(e, MeshError::Syntax { line: 5, .. }), "{e:?}");
    assert!(e.to_string().starts_with("bad.stl:5:"), "{e}");
    let mut lines: Vec<String> = good.lines().map(String::from).collect();
    lines.remove(7); // the first `endfacet`
    let e = TriMesh::parse_stl(lines.join("\n").as_bytes(), "bad.stl").unwrap_err();
    assert!(matches!(e, MeshError::Syntax { line: 8, .. }), "{e:?}");
    let mut bin = binary_stl(&v, &t);
    bin.truncate(84 + 50 * 5 + 7);
    let e = TriMesh::parse_stl(&bin, "trunc.stl").unwrap_err();
    assert!(matches!(e, MeshError::BadStl { .. }), "{e:?}");
    // A binary facet with two equal corners is degenerate and named by its number.
    let mut bin = binary_stl(&v, &t);
    let f3 = 84 + 50 * 2 + 12;
    let first: Vec<u8> = bin[f3..f3 + 12].to_vec();
    bin[f3 + 12..f3 + 24].copy_from_slice(&first);
    let e = TriMesh::parse_stl(&bin, "deg.stl").unwrap_err();
    assert!(e.to_string().contains("facet 3"), "{e}");
    let e = TriMesh::read(std::env::temp_dir().join("whatever.ply")).unwrap_err();
    assert!(matches!(e, MeshError::Io { .. } | MeshError::UnknownFormat { .. }));
}

/// Never panic on any byte input: random bytes and random mutations of valid files
/// (a deterministic xorshift generator; no proptest dependency). Every accepted mesh has
/// finite vertices and in-range indices.
#[test]
fn garbage_input_never_panics() {
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    let (v, t) = cube();
    let seeds: Vec<Vec<u8>> = vec![
        ascii_stl(&v, &t).into_bytes(),
        binary_stl(&v, &t),
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf -1 -2/3/4 -3//1\n".to_vec(),
    ];
    let mut accepted = 0;
    for iter in 0..6000 {
        let bytes: Vec<u8> = if iter % 3 == 0 {
            let n = (next() % 400) as usize;
            (0..n).map(|_| next() as u8).collect()
        } else {
            let mut b = seeds[(next() % 3) as usize].clone();
            for _ in 0..(1 + next() % 6) {
                let i = (next() as usize) % b.len();
                match next() % 4 {
                    0 => b[i] = next() as u8,
                    1 => b[i] = b" -/0123456789e.\nvf"[(next() % 18) as usize],
                    2 => b.truncate(i),
                    _ => b.insert(i, next() as u8),
                }
                if b.is_empty() {
                    break;
                }
            }
            b
        };
        for m in [TriMesh::parse_stl(&bytes, "g.stl"), TriMesh::parse_obj(&bytes, "g.obj")].into_iter().flatten() {
            accepted += 1;
            assert!(m.vertices().iter().all(|p| p.iter().all(|x| x.is_finite())));
            assert!(m.triangles().iter().flatten().all(|&i| (i as usize) < m.vertices().len()));
            let _ = m.check_closed();
            let _ = m.mass_properties(1.0);
        }
    }
    // Some mutations must stay valid, or the loop would test errors only.
    assert!(accepted > 100, "only {accepted} inputs accepted");
}

/// Windows line endings and a UTF-8 byte-order mark do not change what is read (ASCII STL
/// and OBJ); error line numbers still count lines.
#[test]
fn crlf_and_bom_are_accepted() {
    let (v, t) = cube();
    let unix = TriMesh::parse_stl(ascii_stl(&v, &t).as_bytes(), "a.stl").unwrap();
    let mut dos = b"\xEF\xBB\xBF".to_vec();
    dos.extend_from_slice(ascii_stl(&v, &t).replace('\n', "\r\n").as_bytes());
    let d = TriMesh::parse_stl(&dos, "d.stl").unwrap();
    assert_eq!(unix.vertices(), d.vertices());
    assert_eq!(unix.triangles(), d.triangles());
    let obj = "\u{feff}v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nv 0 0 1\r\nf 1 3 2\r\nf 1 2 4\r\nf 2 3 4\r\nf 1 4 3\r\n";
    let m = TriMesh::parse_obj(obj.as_bytes(), "t.obj").unwrap();
    m.check_closed().unwrap();
    assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-15);
    let e = TriMesh::parse_obj(b"\xEF\xBB\xBFv 0 0 0\r\nv 1 x 0\r\n", "bad.obj").unwrap_err();
    assert!(matches!(e, MeshError::Syntax { line: 2, .. }), "{e:?}");
}
