//! `isph-fmu-bundle`: build the FMU library and pack it with a case into an FMI 3.0
//! `.fmu` (modelDescription.xml, binaries/x86_64-linux/isph_fmu.so, resources/case.toml).
//!
//! ```sh
//! cargo run --release -p isph-fmu --bin isph-fmu-bundle            # the 2D dam break
//! cargo run --release -p isph-fmu --bin isph-fmu-bundle -- --case examples/iceoryx2_rigid_body/case.toml
//! ```

use anyhow::{bail, Context, Result};
use clap::Parser;
use isph_fmu::{instance, model};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Pack the isph FMU with a case.
#[derive(Parser, Debug)]
#[command(name = "isph-fmu-bundle", version, about)]
struct Cli {
    /// The case the FMU carries (its probes and bodies become the FMU's variables).
    #[arg(long, default_value = "cases/dam_break_2d.toml")]
    case: PathBuf,
    /// The .fmu to write. Default: target/fmu/isph_<case name>.fmu.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Use this already built library instead of running `cargo build`.
    #[arg(long)]
    library: Option<PathBuf>,
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Build the cdylib in release mode; return its path.
fn build_library() -> Result<PathBuf> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let st = Command::new(cargo)
        .args(["build", "--release", "-p", "isph-fmu", "--lib"])
        .current_dir(workspace_root())
        .status()
        .context("cannot run cargo")?;
    if !st.success() {
        bail!("cargo build of the FMU library failed");
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"));
    Ok(target
        .join("release")
        .join(format!("lib{}.so", model::MODEL_IDENTIFIER)))
}

fn main() -> std::process::ExitCode {
    match run_main() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // The message and its causes, no backtrace (a user's error; as
            // `isph_runner::report_error`, which the FMU's dependencies leave out).
            eprintln!("Error: {e}");
            for c in e.chain().skip(1) {
                eprintln!("  caused by: {c}");
            }
            std::process::ExitCode::FAILURE
        }
    }
}

fn run_main() -> Result<()> {
    let cli = Cli::parse();
    if !cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        bail!("this bundler packs x86_64-linux binaries only");
    }
    let case_path = if cli.case.is_relative() && !cli.case.exists() {
        workspace_root().join(&cli.case)
    } else {
        cli.case.clone()
    };
    let case = instance::load_case(&case_path, &[]).map_err(anyhow::Error::msg)?;
    let dir = case_path.parent().unwrap_or(Path::new("."));
    let meta = instance::metadata(&case, dir).map_err(anyhow::Error::msg)?;
    let vars = model::variables(&case, &meta);
    let xml = model::model_description(&case, &vars);
    // The bundled case: the file as written, without its [[plugins]] (an FMU runs none).
    let mut text = std::fs::read_to_string(&case_path)?;
    if let Ok(mut doc) = text.parse::<toml_edit::DocumentMut>() {
        doc.remove("plugins");
        text = doc.to_string();
    }
    let lib = match cli.library {
        Some(l) => l,
        None => build_library()?,
    };
    let so = std::fs::read(&lib).with_context(|| format!("cannot read {}", lib.display()))?;
    let out = cli.out.unwrap_or_else(|| {
        workspace_root()
            .join("target/fmu")
            .join(format!("isph_{}.fmu", case.name))
    });
    if let Some(p) = out.parent() {
        std::fs::create_dir_all(p)?;
    }
    let f =
        std::fs::File::create(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut z = zip::ZipWriter::new(f);
    let opt = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    z.start_file("modelDescription.xml", opt)?;
    z.write_all(xml.as_bytes())?;
    z.start_file(
        format!("binaries/x86_64-linux/{}.so", model::MODEL_IDENTIFIER),
        opt.unix_permissions(0o755),
    )?;
    z.write_all(&so)?;
    z.start_file("resources/case.toml", opt)?;
    z.write_all(text.as_bytes())?;
    z.start_file("documentation/index.html", opt)?;
    z.write_all(
        format!(
            "<html><body><h1>isph FMU: {}</h1><p>Stabilized ISPH (Asai et al. 2012) as an FMI 3.0 \
             co-simulation FMU. Variables: {} (see modelDescription.xml).</p></body></html>\n",
            case.name,
            vars.len()
        )
        .as_bytes(),
    )?;
    z.finish()?;
    println!(
        "wrote {} ({} variables, case {})",
        out.display(),
        vars.len(),
        case.name
    );
    Ok(())
}
