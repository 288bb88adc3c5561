//! Links the `resetlab` binary statically on Linux with glibc, when the C library's static
//! archives are installed (Debian: libc6-dev, which a C toolchain brings).
//!
//! Why: a script pays for the whole process, and loading shared libraries is most of what a short
//! call costs. A dynamic Rust binary spends ≈ 0.3 ms in the dynamic loader before `main` (mapping
//! libc, libm and libgcc_s, binding their symbols; libgcc_s's start-up also queries the CPU, which
//! is slow in a virtual machine); a static one starts faster than `/bin/true`
//! (`bench/cli_hosidf.sh`).
//!
//! How: the result is what `-C target-feature=+crt-static` gives (a static-pie over the same
//! standard library), for this binary only. That flag cannot be given to one package: set in a
//! Cargo config it reaches the desktop app (which loads its graphics libraries at run time) and,
//! without `--target`, the proc-macros, which cannot be static. rustc links every binary with
//! `-lgcc_s -lutil -lrt -lpthread -lm -ldl -lc`; a directory of linker scripts under `OUT_DIR`,
//! searched first and only by this binary, names the static archive for each, and `-static-pie`
//! makes the C driver start the program without the dynamic loader.
//!
//! When an archive is missing, the C driver cannot link a static-pie (gcc before 8, a glibc
//! without `rcrt1.o`: a probe program is linked first), the target is not linux-gnu, the build is
//! a cross build, the flags choose a relocation model, or `RESETLAB_CLI_DYNAMIC` is set, the binary
//! is linked as any Rust binary is: the same program, a little slower to start.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::{env, fs};

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=RESETLAB_CLI_DYNAMIC");
    let var = |k: &str| env::var(k).unwrap_or_default();
    let linker_var = format!(
        "CARGO_TARGET_{}_LINKER",
        var("TARGET").to_uppercase().replace('-', "_")
    );
    println!("cargo:rerun-if-env-changed={linker_var}");
    if var("CARGO_CFG_TARGET_FEATURE")
        .split(',')
        .any(|f| f == "crt-static")
    {
        // Static already, by the user's flags.
        println!("cargo:rustc-env=RESETLAB_CLI_LINK=static");
        return;
    }
    if var("CARGO_CFG_TARGET_OS") != "linux"
        || var("CARGO_CFG_TARGET_ENV") != "gnu"
        // The host's C compiler finds the host's archives: not for a cross build.
        || var("HOST") != var("TARGET")
        // `-C relocation-model=static` makes rustc pass `-no-pie`, which `-static-pie` contradicts.
        || var("CARGO_ENCODED_RUSTFLAGS").contains("relocation-model")
        || env::var_os("RESETLAB_CLI_DYNAMIC").is_some()
    {
        return;
    }
    let Some(out) = env::var_os("OUT_DIR").map(PathBuf::from) else {
        return;
    };
    // The C driver rustc links with: the linker Cargo configured (RUSTC_LINKER, from a config
    // file or CARGO_TARGET_<T>_LINKER), else rustc's default `cc` (rustc does not read CC).
    let cc = env::var("RUSTC_LINKER").unwrap_or_else(|_| "cc".into());
    let why = match write_scripts(&cc, &out.join("static-libs")) {
        None => format!("static C archives not found ({cc} -print-file-name=libc.a)"),
        Some(_) if !links_static_pie(&cc, &out) => format!("{cc} cannot link a static-pie"),
        Some(dir) => {
            println!("cargo:rustc-link-arg-bin=resetlab=-L{}", dir.display());
            println!("cargo:rustc-link-arg-bin=resetlab=-static-pie");
            // For the test that checks the link took (tests/linking.rs).
            println!("cargo:rustc-env=RESETLAB_CLI_LINK=static");
            return;
        }
    };
    println!("cargo:warning={why}: resetlab is linked dynamically");
}

/// Whether the C driver links a static-pie: a one-line C program, linked as the binary will be.
fn links_static_pie(cc: &str, out: &Path) -> bool {
    let (src, exe) = (out.join("probe.c"), out.join("probe"));
    if fs::write(&src, "int main(void) { return 0; }\n").is_err() {
        return false;
    }
    let linked = Command::new(cc)
        .arg("-static-pie")
        .arg("-o")
        .arg(&exe)
        .arg(&src)
        .output()
        .is_ok_and(|o| o.status.success());
    // And it runs (a static-pie whose start-up code is missing crashes at once).
    linked && Command::new(&exe).status().is_ok_and(|s| s.success())
}

/// The archive `lib<name>.a` as the C compiler finds it, if installed.
fn archive(cc: &str, name: &str) -> Option<PathBuf> {
    let out = Command::new(cc)
        .arg(format!("-print-file-name=lib{name}.a"))
        .output()
        .ok()?;
    let path = PathBuf::from(String::from_utf8(out.stdout).ok()?.trim());
    // Not found, the driver echoes the bare name back.
    let found = out.status.success() && path.is_absolute() && path.is_file();
    if found {
        // The scripts name this path: a compiler upgrade that moves it must write them again.
        println!("cargo:rerun-if-changed={}", path.display());
    }
    found.then_some(path)
}

/// One linker script per library rustc names, each pointing at the static archive(s); `None` if
/// any archive is missing.
fn write_scripts(cc: &str, dir: &Path) -> Option<PathBuf> {
    // Quoted: a path may hold spaces.
    let find = |name: &str| archive(cc, name).map(|p| format!("\"{}\"", p.display()));
    let (c, gcc, gcc_eh) = (find("c")?, find("gcc")?, find("gcc_eh")?);
    let mut scripts = vec![
        // The unwinder, statically, as crt-static links it.
        ("gcc_s", format!("INPUT({gcc_eh})")),
        // glibc's static archive needs libgcc's helpers and unwinder, resolved as one group
        // (what the C driver does for `-static`).
        ("c", format!("GROUP({c} {gcc} {gcc_eh})")),
    ];
    for name in ["m", "pthread", "rt", "dl", "util"] {
        scripts.push((name, format!("INPUT({})", find(name)?)));
    }
    fs::create_dir_all(dir).ok()?;
    for (name, text) in scripts {
        fs::write(dir.join(format!("lib{name}.a")), text + "\n").ok()?;
    }
    Some(dir.to_path_buf())
}
