//! Builds the FMU: `<target>/fmu/InstrumentInTube.fmu`.
//!
//! ```text
//! cargo run --release --bin package-fmu              # builds the portable cdylib, then packs
//! cargo run --release --bin package-fmu -- --no-build  # packs an already built cdylib
//! cargo run --release --bin package-fmu -- --native    # the host's build (this machine's glibc)
//! cargo run --release --bin package-fmu -- --out my.fmu
//! ```
//!
//! **Portable binary (Linux).** By default the library is built with `cargo zigbuild` for
//! [`PORTABLE_TARGET`], `x86_64-unknown-linux-gnu.2.17`: linked against the symbols of glibc 2.17
//! (zig provides that glibc's stubs), the baseline of Rust's own x86_64 Linux target, so the FMU
//! loads on any x86_64 Linux with glibc ≥ 2.17 (RHEL/CentOS 7 and later, Ubuntu 14.04 and later,
//! Debian 8 and later). A build on this machine (`--native`) needs the build host's glibc (2.35
//! for `hypot`, 2.34 for the pthread keys, 2.33 for `stat64`, …). `cargo-zigbuild` and `ziglang`
//! come from PyPI (`scripts/requirements.txt`, installed into `.venv` by `scripts/setup.sh`);
//! package-fmu uses `.venv/bin/cargo-zigbuild`, else the one on `PATH`.
//! `fmpy_checks/test_binary.py` reads the packed library's dynamic symbols (`objdump -T`) and
//! fails when it needs a glibc above 2.17 or exports anything but the FMI functions (the exports
//! are restricted by the linker version script `src/fmi/exports.map`, passed by `build.rs`).
//!
//! `<target>` is `$CARGO_TARGET_DIR` when set, else the target directory this program was built
//! into, else `./target`. The archive holds:
//!
//! * `modelDescription.xml`: `modelDescription/modelDescription.xml`, which must equal
//!   `fmi::model_description::render()` (run `cargo run --bin gen-model-description` after changing
//!   the value-reference table);
//! * `binaries/linux64/InstrumentInTube.so`:
//!   `<target>/x86_64-unknown-linux-gnu/fmu-release/libinstrument_in_tube.so` (portable) or
//!   `<target>/fmu-release/libinstrument_in_tube.so` (`--native`), built with the `fmu-release`
//!   profile of Cargo.toml (the release profile with whole-program optimisation);
//! * `resources/`: every `scenes/*.json`, `resources/default_scene.json`, a copy of
//!   `scenes/ch4_translation.json`, and the transfer block's identification table
//!   `resources/transfer_block_table.json` (from the repository's `resources/`);
//! * `documentation/index.html`: what the FMU is, a first run, control use, the reductions, the
//!   input convention, errors, the packed scenes, the variables, the sign conventions.

use instrument_in_tube::fmi::model_description::{self, MODEL_IDENTIFIER};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

/// The FMI platform folder and the file names of the library (as built, as packed).
#[cfg(all(target_os = "linux", target_arch = "x86_64"))]
const PLATFORM: (&str, &str, &str) = ("linux64", "libinstrument_in_tube.so", ".so");
#[cfg(all(target_os = "macos", target_arch = "x86_64"))]
const PLATFORM: (&str, &str, &str) = ("darwin64", "libinstrument_in_tube.dylib", ".dylib");
#[cfg(all(target_os = "windows", target_arch = "x86_64"))]
const PLATFORM: (&str, &str, &str) = ("win64", "instrument_in_tube.dll", ".dll");
#[cfg(not(any(
    all(target_os = "linux", target_arch = "x86_64"),
    all(target_os = "macos", target_arch = "x86_64"),
    all(target_os = "windows", target_arch = "x86_64")
)))]
compile_error!("package-fmu knows the FMI 2.0 platform folders linux64, darwin64 and win64 only");

/// The scene packed as `resources/default_scene.json`.
const DEFAULT_SCENE: &str = "ch4_translation.json";

/// The zigbuild target of the portable Linux binary: x86_64 with the glibc 2.17 baseline.
const PORTABLE_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";
/// The folder under `<target>` where cargo puts the portable build.
const PORTABLE_TARGET_DIR: &str = "x86_64-unknown-linux-gnu";
/// The cargo profile of the shipped binary (Cargo.toml: the release profile with whole-program
/// optimisation); cargo puts its build under `<target>[/<triple>]/fmu-release`.
const FMU_PROFILE: &str = "fmu-release";

struct Options {
    build: bool,
    /// Pack the host's build instead of the portable one.
    native: bool,
    out: Option<PathBuf>,
}

fn parse_args() -> Result<Options, String> {
    let mut opts = Options {
        build: true,
        native: !cfg!(target_os = "linux"),
        out: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--no-build" => opts.build = false,
            "--native" => opts.native = true,
            "--out" | "-o" => {
                opts.out = Some(PathBuf::from(
                    args.next().ok_or("--out needs a path".to_string())?,
                ))
            }
            "-h" | "--help" => {
                println!(
                    "usage: package-fmu [--no-build] [--native] [--out PATH]\n\
                     Builds the cdylib (Linux: cargo zigbuild --profile {FMU_PROFILE} --lib --target {PORTABLE_TARGET}; \
                     --native: cargo build --profile {FMU_PROFILE} --lib) and packs <target>/fmu/{MODEL_IDENTIFIER}.fmu"
                );
                std::process::exit(0);
            }
            other => return Err(format!("unknown argument {other:?} (try --help)")),
        }
    }
    Ok(opts)
}

/// The cargo target directory.
fn target_dir(manifest_dir: &Path) -> PathBuf {
    if let Some(d) = std::env::var_os("CARGO_TARGET_DIR").filter(|d| !d.is_empty()) {
        let d = PathBuf::from(d);
        return if d.is_absolute() {
            d
        } else {
            std::env::current_dir().map(|c| c.join(&d)).unwrap_or(d)
        };
    }
    // This program lives in <target>/<profile>/package-fmu.
    if let Ok(exe) = std::env::current_exe() {
        if let Some(profile_dir) = exe.parent() {
            let name = profile_dir.file_name().and_then(|n| n.to_str());
            if matches!(name, Some("release") | Some("debug")) {
                if let Some(t) = profile_dir.parent() {
                    return t.to_path_buf();
                }
            }
        }
    }
    manifest_dir.join("target")
}

fn build_library(manifest_dir: &Path, target: &Path) -> Result<(), String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    eprintln!("package-fmu: cargo build --profile {FMU_PROFILE} --lib");
    let status = Command::new(&cargo)
        .arg("build")
        .arg("--profile")
        .arg(FMU_PROFILE)
        .arg("--lib")
        .arg("--manifest-path")
        .arg(manifest_dir.join("Cargo.toml"))
        .env("CARGO_TARGET_DIR", target)
        .status()
        .map_err(|e| format!("cannot run {cargo:?}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!(
            "cargo build --profile {FMU_PROFILE} --lib failed ({status})"
        ))
    }
}

/// `cargo-zigbuild`: the one of the project's venv, else the one on PATH.
fn find_zigbuild(manifest_dir: &Path) -> Option<PathBuf> {
    let venv = manifest_dir
        .join(".venv")
        .join("bin")
        .join("cargo-zigbuild");
    if venv.is_file() {
        return Some(venv);
    }
    std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join("cargo-zigbuild"))
            .find(|p| p.is_file())
    })
}

/// Include folders for the FMI headers' bindings (`fmi-sys` runs bindgen): under zigbuild,
/// libclang is pointed at zig's sysroot and no longer finds its own builtin headers (`stddef.h`)
/// nor the C library's. The bindings are the FMI types only, the same for every glibc, so the
/// host's headers serve.
fn bindgen_includes() -> Option<String> {
    let mut resource_dirs: Vec<PathBuf> = std::fs::read_dir("/usr/lib")
        .ok()?
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("llvm-"))
        .flat_map(|e| {
            std::fs::read_dir(e.path().join("lib/clang"))
                .into_iter()
                .flatten()
        })
        .flatten()
        .map(|e| e.path().join("include"))
        .filter(|p| p.join("stddef.h").is_file())
        .collect();
    resource_dirs.sort();
    let builtin = resource_dirs.pop()?;
    Some(format!(
        "-I{} -I/usr/include/x86_64-linux-gnu -I/usr/include",
        builtin.display()
    ))
}

fn build_portable_library(manifest_dir: &Path, target: &Path) -> Result<(), String> {
    let zigbuild = find_zigbuild(manifest_dir).ok_or(
        "cargo-zigbuild not found (run scripts/setup.sh, which installs it into .venv from \
         PyPI, or pass --native to pack a build for this machine's glibc)",
    )?;
    eprintln!(
        "package-fmu: cargo zigbuild --profile {FMU_PROFILE} --lib --target {PORTABLE_TARGET}"
    );
    let mut cmd = Command::new(&zigbuild);
    cmd.arg("zigbuild")
        .arg("--profile")
        .arg(FMU_PROFILE)
        .arg("--lib")
        .arg("--target")
        .arg(PORTABLE_TARGET)
        .arg("--manifest-path")
        .arg(manifest_dir.join("Cargo.toml"))
        .env("CARGO_TARGET_DIR", target);
    // zig itself comes from the `ziglang` package of the same venv (python3 -m ziglang).
    if let Some(bin) = zigbuild.parent() {
        let path = std::env::var_os("PATH").unwrap_or_default();
        let mut dirs = vec![bin.to_path_buf()];
        dirs.extend(std::env::split_paths(&path));
        if let Ok(joined) = std::env::join_paths(dirs) {
            cmd.env("PATH", joined);
        }
    }
    let var = format!("BINDGEN_EXTRA_CLANG_ARGS_{PORTABLE_TARGET_DIR}");
    if std::env::var_os(&var).is_none() {
        if let Some(args) = bindgen_includes() {
            cmd.env(&var, args);
        }
    }
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run {}: {e}", zigbuild.display()))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!(
            "cargo zigbuild --profile {FMU_PROFILE} --lib --target {PORTABLE_TARGET} failed ({status})"
        ))
    }
}

fn read(path: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// The scene files, sorted by name.
fn scenes(manifest_dir: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let dir = manifest_dir.join("scenes");
    let mut out = Vec::new();
    let entries =
        std::fs::read_dir(&dir).map_err(|e| format!("cannot list {}: {e}", dir.display()))?;
    for entry in entries {
        let path = entry.map_err(|e| e.to_string())?.path();
        if path.extension().and_then(|e| e.to_str()) != Some("json") {
            continue;
        }
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| format!("scene file name is not UTF-8: {}", path.display()))?
            .to_string();
        if name == "default_scene.json" {
            return Err(
                "scenes/default_scene.json would clash with the packed default scene".into(),
            );
        }
        out.push((name, read(&path)?));
    }
    out.sort();
    if !out.iter().any(|(n, _)| n == DEFAULT_SCENE) {
        return Err(format!(
            "the default scene scenes/{DEFAULT_SCENE} is missing"
        ));
    }
    Ok(out)
}

fn package(opts: &Options) -> Result<PathBuf, String> {
    let manifest_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let target = target_dir(&manifest_dir);

    // modelDescription.xml: the committed file, which must be what the table renders.
    let md_path = manifest_dir
        .join("modelDescription")
        .join("modelDescription.xml");
    let md = String::from_utf8(read(&md_path)?)
        .map_err(|_| format!("{} is not UTF-8", md_path.display()))?;
    if md != model_description::render() {
        return Err(format!(
            "{} differs from the value-reference table (src/fmi/variables.rs): run `cargo run --bin gen-model-description` and commit the result",
            md_path.display()
        ));
    }

    if opts.build && opts.native {
        build_library(&manifest_dir, &target)?;
    } else if opts.build {
        build_portable_library(&manifest_dir, &target)?;
    }
    let (platform, lib_name, lib_ext) = PLATFORM;
    let lib_path = if opts.native {
        target.join(FMU_PROFILE).join(lib_name)
    } else {
        target
            .join(PORTABLE_TARGET_DIR)
            .join(FMU_PROFILE)
            .join(lib_name)
    };
    if !lib_path.is_file() {
        return Err(format!(
            "{} is missing: build it first (package-fmu without --no-build)",
            lib_path.display()
        ));
    }
    eprintln!("package-fmu: packing {}", lib_path.display());
    let lib = read(&lib_path)?;
    if !lib.windows(b"fmi2DoStep".len()).any(|w| w == b"fmi2DoStep") {
        eprintln!(
            "package-fmu: warning: {} does not mention fmi2DoStep; the FMU will not load",
            lib_path.display()
        );
    }
    let scenes = scenes(&manifest_dir)?;
    let default_scene = scenes
        .iter()
        .find(|(n, _)| n == DEFAULT_SCENE)
        .map(|(_, b)| b.clone())
        .unwrap_or_default();
    let listed: Vec<(String, String)> = scenes
        .iter()
        .map(|(name, bytes)| {
            let description = serde_json::from_slice::<serde_json::Value>(bytes)
                .ok()
                .and_then(|v| v["description"].as_str().map(str::to_owned))
                .unwrap_or_default();
            (name.clone(), description)
        })
        .collect();
    let doc = model_description::render_documentation(&listed);

    let out = match &opts.out {
        Some(p) => p.clone(),
        None => target.join("fmu").join(format!("{MODEL_IDENTIFIER}.fmu")),
    };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    // Write beside the destination and rename, so that a reader never sees half an archive.
    let tmp = out.with_extension("fmu.partial");
    let file =
        std::fs::File::create(&tmp).map_err(|e| format!("cannot create {}: {e}", tmp.display()))?;
    let mut zip = ZipWriter::new(file);
    let zerr = |e: zip::result::ZipError| format!("writing {}: {e}", tmp.display());
    let ioerr = |e: std::io::Error| format!("writing {}: {e}", tmp.display());
    let text = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let exec = text.unix_permissions(0o755);

    zip.start_file("modelDescription.xml", text).map_err(zerr)?;
    zip.write_all(md.as_bytes()).map_err(ioerr)?;
    zip.add_directory("binaries/", text).map_err(zerr)?;
    zip.add_directory(format!("binaries/{platform}/"), text)
        .map_err(zerr)?;
    zip.start_file(
        format!("binaries/{platform}/{MODEL_IDENTIFIER}{lib_ext}"),
        exec,
    )
    .map_err(zerr)?;
    zip.write_all(&lib).map_err(ioerr)?;
    zip.add_directory("resources/", text).map_err(zerr)?;
    zip.start_file("resources/default_scene.json", text)
        .map_err(zerr)?;
    zip.write_all(&default_scene).map_err(ioerr)?;
    for (name, bytes) in &scenes {
        zip.start_file(format!("resources/{name}"), text)
            .map_err(zerr)?;
        zip.write_all(bytes).map_err(ioerr)?;
    }
    let table_name = instrument_in_tube::transfer_block::table::FILE_NAME;
    let table = read(&manifest_dir.join("resources").join(table_name))?;
    zip.start_file(format!("resources/{table_name}"), text)
        .map_err(zerr)?;
    zip.write_all(&table).map_err(ioerr)?;
    zip.add_directory("documentation/", text).map_err(zerr)?;
    zip.start_file("documentation/index.html", text)
        .map_err(zerr)?;
    zip.write_all(doc.as_bytes()).map_err(ioerr)?;
    let file = zip.finish().map_err(zerr)?;
    file.sync_all().map_err(ioerr)?;
    drop(file);
    std::fs::rename(&tmp, &out)
        .map_err(|e| format!("cannot move {} to {}: {e}", tmp.display(), out.display()))?;
    Ok(out)
}

fn main() -> ExitCode {
    let result = parse_args().and_then(|opts| package(&opts));
    match result {
        Ok(path) => {
            println!("{}", path.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("package-fmu: error: {e}");
            ExitCode::FAILURE
        }
    }
}
