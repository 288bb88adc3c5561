//! The build script links `resetlab` statically where it can (build.rs: the dynamic loader is
//! most of a short call's cost). This checks what it says against the binary itself: a static
//! binary has no program interpreter (no PT_INTERP header), a dynamic one names ld.so.

#![cfg(target_os = "linux")]

/// Whether the 64-bit little-endian ELF image `elf` has a PT_INTERP program header.
fn has_interpreter(elf: &[u8]) -> bool {
    assert_eq!(&elf[..4], b"\x7fELF", "not an ELF file");
    assert_eq!((elf[4], elf[5]), (2, 1), "not a 64-bit little-endian ELF");
    let u16_at = |o: usize| u16::from_le_bytes([elf[o], elf[o + 1]]) as usize;
    let mut off = [0u8; 8];
    off.copy_from_slice(&elf[0x20..0x28]);
    let ph_off = u64::from_le_bytes(off) as usize;
    let (ph_size, ph_num) = (u16_at(0x36), u16_at(0x38));
    (0..ph_num).any(|k| {
        let o = ph_off + k * ph_size;
        u32::from_le_bytes([elf[o], elf[o + 1], elf[o + 2], elf[o + 3]]) == 3
    })
}

#[test]
fn the_binary_is_linked_as_the_build_script_says() {
    let elf = std::fs::read(env!("CARGO_BIN_EXE_resetlab")).expect("read the binary");
    if cfg!(target_pointer_width = "64") && cfg!(target_endian = "little") {
        let static_link = option_env!("RESETLAB_CLI_LINK") == Some("static");
        assert_eq!(has_interpreter(&elf), !static_link);
    }
}

/// The parser against a binary known to be dynamic: this test binary itself (rustc links tests as
/// any Rust program, with the loader).
#[test]
fn a_test_binary_has_an_interpreter() {
    // Unless the user's flags link everything statically.
    let crt_static = cfg!(target_feature = "crt-static");
    if cfg!(target_pointer_width = "64") && cfg!(target_endian = "little") && !crt_static {
        let me = std::fs::read(std::env::current_exe().expect("own path")).expect("read self");
        assert!(has_interpreter(&me));
    }
}
