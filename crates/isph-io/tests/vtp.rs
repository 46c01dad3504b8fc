//! The binary VTP frame decoded by hand from its XML offsets: every array's block holds
//! the particles' values (Float32 rounding), in particle order; the ASCII frame carries
//! the same arrays.

use isph_core::{Kind, Particles, NO_BODY};
use isph_io::{write_vtp, VtpEncoding};
use nalgebra::Vector2;

fn particles() -> Particles<2> {
    let mut p = Particles::<2>::default();
    for i in 0..7 {
        let kind = if i < 5 { Kind::Fluid } else { Kind::Wall };
        p.push(
            Vector2::new(0.1 * i as f64, 0.3 - 0.01 * i as f64),
            kind,
            NO_BODY,
        );
        let k = p.len() - 1;
        p.p[k] = 1000.0 * i as f64 + 0.125;
        p.vel[k] = Vector2::new(-0.5 * i as f64, 2.0);
        p.rho[k] = 998.0 + i as f64;
        p.free_surface[k] = i % 2 == 0;
    }
    p
}

/// The blocks of the appended section, by array name (the points' array is "").
fn blocks(file: &[u8]) -> Vec<(String, String, usize, Vec<u8>)> {
    let mark = b"<AppendedData encoding=\"raw\">\n_";
    let at = file
        .windows(mark.len())
        .position(|w| w == mark)
        .expect("an appended section")
        + mark.len();
    let head = std::str::from_utf8(&file[..at]).unwrap();
    let attr = |el: &str, key: &str| -> Option<String> {
        let k = el.find(&format!(" {key}=\""))? + key.len() + 3;
        Some(el[k..k + el[k..].find('"')?].to_string())
    };
    head.split("<DataArray")
        .skip(1)
        .map(|el| {
            let el = &el[..el.find("/>").unwrap()];
            let off: usize = attr(el, "offset").unwrap().parse().unwrap();
            let len = u64::from_le_bytes(file[at + off..at + off + 8].try_into().unwrap()) as usize;
            (
                attr(el, "Name").unwrap_or_default(),
                attr(el, "type").unwrap(),
                attr(el, "NumberOfComponents").unwrap().parse().unwrap(),
                file[at + off + 8..at + off + 8 + len].to_vec(),
            )
        })
        .collect()
}

fn f32s(b: &[u8]) -> Vec<f32> {
    b.chunks(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

#[test]
fn binary_frame_blocks_hold_the_particles() {
    let p = particles();
    let dir = std::env::temp_dir().join(format!("isph-vtp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("frame.vtp");
    write_vtp(&path, &p, VtpEncoding::Binary).unwrap();
    let file = std::fs::read(&path).unwrap();
    assert!(file.ends_with(b"\n</AppendedData>\n</VTKFile>\n"));
    let b = blocks(&file);
    let names: Vec<&str> = b.iter().map(|x| x.0.as_str()).collect();
    assert_eq!(
        names,
        [
            "",
            "connectivity",
            "offsets",
            "pressure",
            "velocity",
            "density",
            "free_surface",
            "kind",
            "id"
        ]
    );
    let n = p.len();
    for (name, ty, comps, bytes) in &b {
        let size = match ty.as_str() {
            "Float32" | "Int32" | "UInt32" => 4,
            "UInt8" => 1,
            t => panic!("{name}: type {t}"),
        };
        assert_eq!(bytes.len(), n * comps * size, "{name}");
    }
    let pts = f32s(&b[0].3);
    let vel = f32s(&b[4].3);
    for i in 0..n {
        assert_eq!(pts[3 * i], p.pos[i].x as f32);
        assert_eq!(pts[3 * i + 1], p.pos[i].y as f32);
        assert_eq!(pts[3 * i + 2], 0.0, "2D frames get z = 0");
        assert_eq!(vel[3 * i], p.vel[i].x as f32);
        assert_eq!(f32s(&b[3].3)[i], p.p[i] as f32);
        assert_eq!(f32s(&b[5].3)[i], p.rho[i] as f32);
        assert_eq!(b[6].3[i], u8::from(p.free_surface[i]));
        assert_eq!(b[7].3[i], u8::from(p.kind[i] == Kind::Wall));
        let id = u32::from_le_bytes(b[8].3[4 * i..4 * i + 4].try_into().unwrap());
        assert_eq!(id, p.id[i]);
        let off = i32::from_le_bytes(b[2].3[4 * i..4 * i + 4].try_into().unwrap());
        assert_eq!(off as usize, i + 1);
    }
    // The ASCII frame: text, the same arrays by name.
    write_vtp(&path, &p, VtpEncoding::Ascii).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    for name in [
        "pressure",
        "velocity",
        "density",
        "free_surface",
        "kind",
        "id",
    ] {
        assert!(text.contains(&format!("Name=\"{name}\"")), "{name}");
    }
    assert!(!text.contains("AppendedData"));
    let _ = std::fs::remove_dir_all(&dir);
}
