//! Particle frames as ParaView reads them: the binary and the ASCII VTP of the same run,
//! read back by VTK's own `vtkXMLPolyDataReader` (PyPI `vtk`, installed by .ci/run),
//! hold the same particles and fields.

use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "../../../tests/support/peer_python.rs"]
mod peer_python;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run_with_frames(out: &Path, format: &str) {
    let _ = std::fs::remove_dir_all(out);
    let o = Command::new(env!("CARGO_BIN_EXE_isph"))
        .args(["run", "cases/dam_break_2d.toml", "--threads", "1", "--out"])
        .arg(out)
        .args([
            "--set",
            "particles.d0=0.04",
            "--set",
            "time.end=0.1",
            "--set",
            "output.frame_interval=0.05",
            "--set",
            &format!("output.frame_format=\"{format}\""),
        ])
        .current_dir(repo())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// What VTK reads from a frame: point count, then per array its name, components and
/// values, compared in Python between the binary and the ASCII frame.
const READ_BACK: &str = r#"
import sys, vtk
from vtk.util.numpy_support import vtk_to_numpy
import numpy as np

def read(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0:
        sys.exit(f"{path}: VTK error {r.GetErrorCode()}")
    d = r.GetOutput()
    pts = vtk_to_numpy(d.GetPoints().GetData()).astype(np.float64)
    pd = d.GetPointData()
    arrays = {pd.GetArrayName(k): vtk_to_numpy(pd.GetArray(k)).astype(np.float64)
              for k in range(pd.GetNumberOfArrays())}
    return d.GetNumberOfPoints(), d.GetNumberOfVerts(), pts, arrays

nb, vb, pb, ab = read(sys.argv[1])
na, va, pa, aa = read(sys.argv[2])
assert nb == na > 100 and vb == va == nb, (nb, na, vb, va)
assert set(ab) == set(aa) == {"pressure", "velocity", "density", "free_surface", "kind", "id"}, (ab.keys(), aa.keys())
# Float32 against 10 significant digits: equal to float32 rounding.
def close(x, y, what):
    scale = max(1.0, float(np.abs(y).max()))
    err = float(np.abs(x - y).max())
    assert err <= 1e-6 * scale, (what, err, scale)
close(pb, pa, "points")
for k in ("pressure", "velocity", "density"):
    close(ab[k], aa[k], k)
for k in ("free_surface", "kind", "id"):
    assert np.array_equal(ab[k], aa[k]), k
assert float(np.abs(aa["pressure"]).max()) > 100.0
print(f"OK {nb} points")
"#;

#[test]
fn binary_and_ascii_frames_read_back_equal_in_vtk() {
    let Some(py) = peer_python::python_with(&repo(), "vtk") else {
        return;
    };
    let root = repo().join("target/test-scratch");
    let (bin, asc) = (root.join("frames_binary"), root.join("frames_ascii"));
    run_with_frames(&bin, "vtp");
    run_with_frames(&asc, "vtp_ascii");
    let (fb, fa) = (
        bin.join("frames/frame_00002.vtp"),
        asc.join("frames/frame_00002.vtp"),
    );
    let (sb, sa) = (
        std::fs::metadata(&fb).unwrap().len(),
        std::fs::metadata(&fa).unwrap().len(),
    );
    // The point of the binary frame: well under half the ASCII one's bytes.
    assert!(2 * sb < sa, "binary {sb} B, ASCII {sa} B");
    let o = Command::new(py)
        .args(["-c", READ_BACK])
        .arg(&fb)
        .arg(&fa)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    eprintln!(
        "{} binary {sb} B, ASCII {sa} B",
        String::from_utf8_lossy(&o.stdout).trim()
    );
}
