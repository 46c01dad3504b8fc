//! `isph-io`: output writers. Probe CSV (`t` then one column per probe, SI units),
//! VTK XML PolyData particle frames with a ParaView `.pvd` time collection, and the
//! run summary (JSON).
#![warn(missing_docs)]

pub mod plot;

use isph_core::{Kind, Particles};
use serde::Serialize;
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// An output could not be written.
#[derive(Debug, Error)]
#[error("cannot write {path}: {source}")]
pub struct IoError {
    /// The file.
    pub path: PathBuf,
    /// The OS error.
    #[source]
    pub source: std::io::Error,
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> IoError + '_ {
    move |source| IoError {
        path: path.to_path_buf(),
        source,
    }
}

/// Probe time series as CSV. Every row is flushed, so the file on disk is complete up
/// to the last sample even when a run stops with an error.
pub struct ProbeCsv {
    path: PathBuf,
    out: BufWriter<File>,
    line: String,
}

impl ProbeCsv {
    /// Create the file and write the header `t,<name>,...`.
    pub fn create(path: &Path, names: &[&str]) -> Result<Self, IoError> {
        let f = File::create(path).map_err(io_err(path))?;
        let mut s = Self {
            path: path.to_path_buf(),
            out: BufWriter::new(f),
            line: String::new(),
        };
        s.line.push('t');
        for n in names {
            s.line.push(',');
            s.line.push_str(n);
        }
        s.line.push('\n');
        s.flush_line()?;
        Ok(s)
    }

    /// Continue an existing file (a resumed run): cut it to its first `len` bytes (the
    /// rows written up to the restart point; a row is written whole, in one flush) and
    /// append after them. Fails when the file is shorter than `len`.
    pub fn append(path: &Path, len: u64) -> Result<Self, IoError> {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(io_err(path))?;
        let have = f.metadata().map_err(io_err(path))?.len();
        if have < len {
            return Err(IoError {
                path: path.to_path_buf(),
                source: std::io::Error::new(
                    std::io::ErrorKind::UnexpectedEof,
                    format!("{have} bytes, the restart point needs {len}"),
                ),
            });
        }
        f.set_len(len).map_err(io_err(path))?;
        drop(f);
        let f = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(io_err(path))?;
        Ok(Self {
            path: path.to_path_buf(),
            out: BufWriter::new(f),
            line: String::new(),
        })
    }

    fn flush_line(&mut self) -> Result<(), IoError> {
        self.out
            .write_all(self.line.as_bytes())
            .and_then(|_| self.out.flush())
            .map_err(io_err(&self.path))?;
        self.line.clear();
        Ok(())
    }

    /// Append one row. Values are written with 17 significant digits (round-trip exact).
    pub fn write_row(&mut self, t: f64, values: &[f64]) -> Result<(), IoError> {
        let _ = write!(self.line, "{t:.17e}");
        for v in values {
            let _ = write!(self.line, ",{v:.17e}");
        }
        self.line.push('\n');
        self.flush_line()
    }
}

/// Read a probe CSV back: the header names and the rows (first column `t`).
pub fn read_probe_csv(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), IoError> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    Ok((header, rows))
}

/// How a VTP frame stores its arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VtpEncoding {
    /// Raw little-endian arrays appended after the XML (`<AppendedData
    /// encoding="raw">`, UInt64 block headers), as ParaView's own writers do: positions,
    /// pressure, velocity and density as Float32, about 42 bytes per particle.
    #[default]
    Binary,
    /// ASCII arrays in the XML, Float64 to 10 significant digits (about 150 bytes per
    /// particle).
    Ascii,
}

/// Write one particle frame as VTK XML PolyData: points with pressure, velocity,
/// density, free-surface flag, kind (0 fluid, 1 wall) and id. 2D frames get z = 0.
pub fn write_vtp<const D: usize>(
    path: &Path,
    p: &Particles<D>,
    encoding: VtpEncoding,
) -> Result<(), IoError> {
    match encoding {
        VtpEncoding::Binary if p.len() > i32::MAX as usize => Err(IoError {
            path: path.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!(
                    "{} particles exceed a binary frame's Int32 indices",
                    p.len()
                ),
            ),
        }),
        VtpEncoding::Binary => std::fs::write(path, vtp_binary(p)).map_err(io_err(path)),
        VtpEncoding::Ascii => write_vtp_ascii(path, p),
    }
}

/// A frame with its arrays appended raw (`VtpEncoding::Binary`).
fn vtp_binary<const D: usize>(p: &Particles<D>) -> Vec<u8> {
    let n = p.len();
    let mut xml = String::with_capacity(2048);
    let mut blob: Vec<u8> = Vec::with_capacity(n * 42 + 128);
    // One array: its XML element pointing at its block, and the block (a UInt64 byte
    // count, then the values).
    let mut array = |xml: &mut String,
                     ty: &str,
                     name: &str,
                     comps: usize,
                     bytes: &mut dyn FnMut(&mut Vec<u8>)| {
        let name = if name.is_empty() {
            String::new()
        } else {
            format!(" Name=\"{name}\"")
        };
        let _ = writeln!(
            xml,
            "<DataArray type=\"{ty}\"{name} NumberOfComponents=\"{comps}\" format=\"appended\" offset=\"{}\"/>",
            blob.len()
        );
        let at = blob.len();
        blob.extend_from_slice(&0u64.to_le_bytes());
        bytes(&mut blob);
        let len = (blob.len() - at - 8) as u64;
        blob[at..at + 8].copy_from_slice(&len.to_le_bytes());
    };
    let vec3 = |v: &[nalgebra::SVector<f64, D>], b: &mut Vec<u8>| {
        for x in v {
            for k in 0..3 {
                let c = if k < D { x[k] } else { 0.0 };
                b.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
    };
    let scalars = |v: &[f64], b: &mut Vec<u8>| {
        for x in v {
            b.extend_from_slice(&(*x as f32).to_le_bytes());
        }
    };
    let _ = writeln!(xml, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        xml,
        "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    );
    let _ = writeln!(xml, "<PolyData>");
    let _ = writeln!(
        xml,
        "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );
    xml.push_str("<Points>\n");
    array(&mut xml, "Float32", "", 3, &mut |b| vec3(&p.pos, b));
    xml.push_str("</Points>\n<Verts>\n");
    // Int32 indices: a run holds at most 2·10⁸ particles (`isph_case::MAX_PARTICLES`).
    array(&mut xml, "Int32", "connectivity", 1, &mut |b| {
        (0..n as i32).for_each(|i| b.extend_from_slice(&i.to_le_bytes()))
    });
    array(&mut xml, "Int32", "offsets", 1, &mut |b| {
        (1..=n as i32).for_each(|i| b.extend_from_slice(&i.to_le_bytes()))
    });
    xml.push_str("</Verts>\n<PointData Scalars=\"pressure\" Vectors=\"velocity\">\n");
    array(&mut xml, "Float32", "pressure", 1, &mut |b| {
        scalars(&p.p, b)
    });
    array(&mut xml, "Float32", "velocity", 3, &mut |b| vec3(&p.vel, b));
    array(&mut xml, "Float32", "density", 1, &mut |b| {
        scalars(&p.rho, b)
    });
    array(&mut xml, "UInt8", "free_surface", 1, &mut |b| {
        b.extend(p.free_surface.iter().map(|f| u8::from(*f)))
    });
    array(&mut xml, "UInt8", "kind", 1, &mut |b| {
        b.extend(p.kind.iter().map(|k| u8::from(*k == Kind::Wall)))
    });
    array(&mut xml, "UInt32", "id", 1, &mut |b| {
        p.id.iter()
            .for_each(|i| b.extend_from_slice(&i.to_le_bytes()))
    });
    xml.push_str("</PointData>\n</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_");
    let mut out = xml.into_bytes();
    out.extend_from_slice(&blob);
    out.extend_from_slice(b"\n</AppendedData>\n</VTKFile>\n");
    out
}

/// A frame with ASCII arrays (`VtpEncoding::Ascii`).
fn write_vtp_ascii<const D: usize>(path: &Path, p: &Particles<D>) -> Result<(), IoError> {
    let n = p.len();
    let mut s = String::with_capacity(n * 120 + 1024);
    let _ = writeln!(s, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        s,
        "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">"
    );
    let _ = writeln!(s, "<PolyData>");
    let _ = writeln!(
        s,
        "<Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );
    let vec3 = |s: &mut String, v: &nalgebra::SVector<f64, D>| {
        for k in 0..3 {
            let c = if k < D { v[k] } else { 0.0 };
            let _ = write!(s, "{c:.9e} ");
        }
        s.push('\n');
    };
    s.push_str(
        "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
    );
    for x in &p.pos {
        vec3(&mut s, x);
    }
    s.push_str("</DataArray>\n</Points>\n");
    s.push_str("<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = write!(s, "{i} ");
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n");
    for i in 0..n {
        let _ = write!(s, "{} ", i + 1);
    }
    s.push_str("\n</DataArray>\n</Verts>\n");
    s.push_str("<PointData Scalars=\"pressure\" Vectors=\"velocity\">\n");
    s.push_str("<DataArray type=\"Float64\" Name=\"pressure\" format=\"ascii\">\n");
    for v in &p.p {
        let _ = write!(s, "{v:.9e} ");
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n");
    for u in &p.vel {
        vec3(&mut s, u);
    }
    s.push_str("</DataArray>\n<DataArray type=\"Float64\" Name=\"density\" format=\"ascii\">\n");
    for v in &p.rho {
        let _ = write!(s, "{v:.9e} ");
    }
    s.push_str(
        "\n</DataArray>\n<DataArray type=\"UInt8\" Name=\"free_surface\" format=\"ascii\">\n",
    );
    for v in &p.free_surface {
        let _ = write!(s, "{} ", u8::from(*v));
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"UInt8\" Name=\"kind\" format=\"ascii\">\n");
    for k in &p.kind {
        let _ = write!(s, "{} ", u8::from(*k == Kind::Wall));
    }
    s.push_str("\n</DataArray>\n<DataArray type=\"UInt32\" Name=\"id\" format=\"ascii\">\n");
    for v in &p.id {
        let _ = write!(s, "{v} ");
    }
    s.push_str("\n</DataArray>\n</PointData>\n</Piece>\n</PolyData>\n</VTKFile>\n");
    std::fs::write(path, s).map_err(io_err(path))
}

/// A ParaView `.pvd` collection listing the frames with their times. Rewritten after
/// every frame, so it is always valid.
pub struct PvdCollection {
    path: PathBuf,
    entries: Vec<(f64, String)>,
}

impl PvdCollection {
    /// A collection to be written at `path`.
    pub fn new(path: &Path) -> Self {
        Self {
            path: path.to_path_buf(),
            entries: vec![],
        }
    }
    /// A collection continuing `text`, the collection file as an earlier run wrote it
    /// (a resumed run). Entries it cannot read are an error naming the line.
    pub fn resume(path: &Path, text: &str) -> Result<Self, IoError> {
        let bad = |line: &str| IoError {
            path: path.to_path_buf(),
            source: std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                format!("not a frame entry of this writer: {line}"),
            ),
        };
        let mut entries = Vec::new();
        for line in text.lines().filter(|l| l.starts_with("<DataSet ")) {
            let field = |key: &str| {
                let at = line.find(key)? + key.len();
                let end = line[at..].find('"')? + at;
                Some(&line[at..end])
            };
            let t: f64 = field("timestep=\"")
                .and_then(|v| v.parse().ok())
                .ok_or_else(|| bad(line))?;
            let file = field("file=\"").ok_or_else(|| bad(line))?;
            entries.push((t, file.to_string()));
        }
        Ok(Self {
            path: path.to_path_buf(),
            entries,
        })
    }

    /// Add a frame file (relative to the collection) at time `t` and rewrite the file
    /// (beside it, then renamed over it, so a reader or a killed run never sees half).
    pub fn add(&mut self, t: f64, file: &str) -> Result<(), IoError> {
        self.entries.push((t, file.to_string()));
        self.write()
    }

    /// Write the collection (beside it, then renamed over it).
    pub fn write(&self) -> Result<(), IoError> {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
        );
        for (t, f) in &self.entries {
            let _ = writeln!(s, "<DataSet timestep=\"{t:.9e}\" part=\"0\" file=\"{f}\"/>");
        }
        s.push_str("</Collection>\n</VTKFile>\n");
        write_replacing(&self.path, s.as_bytes())
    }
}

/// One probe's description in the summary.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ProbeInfo {
    /// Name (CSV column).
    pub name: String,
    /// Kind: pressure, density, height, front.
    pub kind: String,
    /// Unit of the values.
    pub unit: String,
    /// Position (m), if any.
    pub position: Option<Vec<f64>>,
}

/// The run summary written as `summary.json`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    /// Case name.
    pub case: String,
    /// Dimension.
    pub dimension: usize,
    /// Fluid particles.
    pub n_fluid: usize,
    /// Wall (dummy) particles.
    pub n_wall: usize,
    /// Steps taken.
    pub steps: u64,
    /// Simulated time reached (s).
    pub t_end: f64,
    /// Wall-clock time of the stepping (s).
    pub wall_time_s: f64,
    /// Mean CG iterations per step.
    pub cg_iterations_mean: f64,
    /// Largest CG iteration count of a step.
    pub cg_iterations_max: usize,
    /// Particle-steps per second of wall time.
    pub particle_steps_per_second: f64,
    /// Wall-time share per phase: neighbours, assembly, cg, other (s).
    pub phase_seconds: [f64; 4],
    /// Threads used.
    pub threads: usize,
    /// Fluid particles removed because they left the domain (splashes).
    pub n_lost: u64,
    /// Probes, in column order.
    pub probes: Vec<ProbeInfo>,
    /// The error that stopped the run, if any.
    pub error: Option<String>,
}

/// Write the summary as pretty JSON.
pub fn write_summary(path: &Path, s: &Summary) -> Result<(), IoError> {
    let text = serde_json::to_string_pretty(s).expect("summary serialises");
    write_replacing(path, (text + "\n").as_bytes())
}

/// Write `bytes` to `path` by writing a file beside it (`NAME.tmp`), syncing it and
/// renaming it over `path`: whoever reads `path`, or a run killed meanwhile, sees the
/// old file or the new one, never a part.
pub fn write_replacing(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let mut f = File::create(&tmp).map_err(io_err(&tmp))?;
    f.write_all(bytes)
        .and_then(|_| f.sync_all())
        .map_err(io_err(&tmp))?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(io_err(path))
}
