//! `cargo fmu [OUT.fmu]`: build the FMU's library in release and zip it with its
//! `modelDescription.xml` into `target/fmu/tvc-plant.fmu` (or OUT.fmu).
//!
//! `tvc-fmu-bundle --lib LIB.so [OUT.fmu]` zips a library already built instead (the test
//! suite's, which `cargo test` builds beside the fmu crate's tests).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use tvc_plant::description::{MODEL_IDENTIFIER, model_description};

fn main() -> ExitCode {
    match bundle() {
        Ok(path) => {
            println!("wrote {}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn bundle() -> Result<PathBuf, String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().ok_or("no workspace root")?.to_path_buf();
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from);
    let mut args = std::env::args_os().skip(1);
    let (mut built, mut out) = (None, None);
    while let Some(a) = args.next() {
        if a == "--lib" {
            built = Some(PathBuf::from(args.next().ok_or("--lib: the library's path")?));
        } else {
            out = Some(PathBuf::from(a));
        }
    }
    let out = out.unwrap_or_else(|| target.join("fmu").join("tvc-plant.fmu"));
    let lib = match built {
        Some(lib) => lib,
        None => {
            let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
            let status = Command::new(cargo)
                .args(["build", "--release", "--quiet", "-p", "tvc-fmu", "--lib"])
                .current_dir(&root)
                .status()
                .map_err(|e| format!("cargo build: {e}"))?;
            if !status.success() {
                return Err("cargo build of the FMU's library failed".into());
            }
            target.join("release").join(format!("lib{MODEL_IDENTIFIER}.so"))
        }
    };
    let binary = std::fs::read(&lib).map_err(|e| format!("{}: {e}", lib.display()))?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    let file = std::fs::File::create(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let mut add = |name: &str, bytes: &[u8]| -> Result<(), String> {
        zip.start_file(name, options).map_err(|e| e.to_string())?;
        zip.write_all(bytes).map_err(|e| e.to_string())
    };
    add("modelDescription.xml", model_description().as_bytes())?;
    add(&format!("binaries/x86_64-linux/{MODEL_IDENTIFIER}.so"), &binary)?;
    add("documentation/index.html", DOC.as_bytes())?;
    zip.finish().map_err(|e| e.to_string())?;
    Ok(out)
}

const DOC: &str = "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>tvc-plant</title></head><body>\
<h1>tvc-plant</h1><p>The Titan IV SRMU two-axis electrohydraulic thrust vector control plant (after Jung, \
MIT 1993) as stepped by the tvc engine: RK4 on a fixed internal step (parameter <code>step</code>). Inputs are \
held over each communication step; make the communication step a whole multiple of <code>step</code>. \
<code>controller = open_loop</code> drives the servovalves from <code>tilt_current</code> and \
<code>rock_current</code>; any other controller follows <code>pitch_command</code> and <code>yaw_command</code>. \
The servovalve currents and supply readings among the outputs are those of the last internal step.</p></body></html>";
