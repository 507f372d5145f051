//! What a shipped binary needs from the system it loads on: the glibc symbol versions an ELF
//! shared object requires (`.gnu.version_r`), and the DLLs a Windows PE file imports. Read from
//! the bytes, so the checks need no binutils and run on the FMU's own archive.

/// A `major.minor[.patch]` version such as glibc's `2.17`.
pub type Version = Vec<u32>;

/// Parses `GLIBC_2.17` into `[2, 17]`; `None` for other version names.
pub fn glibc_version(name: &str) -> Option<Version> {
    let v = name.strip_prefix("GLIBC_")?;
    v.split('.').map(|p| p.parse().ok()).collect()
}

fn u16_at(b: &[u8], at: usize) -> Result<u16, String> {
    b.get(at..at + 2)
        .and_then(|s| s.try_into().ok())
        .map(u16::from_le_bytes)
        .ok_or_else(|| format!("truncated at byte {at}"))
}

fn u32_at(b: &[u8], at: usize) -> Result<u32, String> {
    b.get(at..at + 4)
        .and_then(|s| s.try_into().ok())
        .map(u32::from_le_bytes)
        .ok_or_else(|| format!("truncated at byte {at}"))
}

fn u64_at(b: &[u8], at: usize) -> Result<usize, String> {
    b.get(at..at + 8)
        .and_then(|s| s.try_into().ok())
        .map(u64::from_le_bytes)
        .and_then(|v| usize::try_from(v).ok())
        .ok_or_else(|| format!("truncated at byte {at}"))
}

/// The NUL-terminated string at `at`.
fn c_str(b: &[u8], at: usize) -> Result<String, String> {
    let tail = b
        .get(at..)
        .ok_or_else(|| format!("string offset {at} out of range"))?;
    let end = tail
        .iter()
        .position(|&c| c == 0)
        .ok_or_else(|| format!("unterminated string at {at}"))?;
    Ok(String::from_utf8_lossy(&tail[..end]).into_owned())
}

/// Every version name (e.g. `GLIBC_2.17`) an ELF64 little-endian file requires from its
/// shared libraries, from the `SHT_GNU_verneed` section.
pub fn elf_required_versions(b: &[u8]) -> Result<Vec<String>, String> {
    if b.get(..4) != Some(b"\x7fELF") || b.get(4) != Some(&2) || b.get(5) != Some(&1) {
        return Err("not a 64-bit little-endian ELF file".into());
    }
    let shoff = u64_at(b, 0x28)?;
    let shentsize = usize::from(u16_at(b, 0x3a)?);
    let shnum = usize::from(u16_at(b, 0x3c)?);
    const SHT_GNU_VERNEED: u32 = 0x6fff_fffe;
    let section = |i: usize| -> Result<(u32, usize, usize, usize, usize), String> {
        let h = shoff + i * shentsize;
        Ok((
            u32_at(b, h + 4)?,
            u64_at(b, h + 0x18)?,
            u64_at(b, h + 0x20)?,
            u32_at(b, h + 0x28)? as usize,
            u32_at(b, h + 0x2c)? as usize,
        ))
    };
    let mut names = Vec::new();
    for i in 0..shnum {
        let (kind, offset, _size, link, count) = section(i)?;
        if kind != SHT_GNU_VERNEED {
            continue;
        }
        let (_, strtab, _, _, _) = section(link)?;
        let mut entry = offset;
        for _ in 0..count {
            let aux_count = u16_at(b, entry + 2)?;
            let mut aux = entry + u32_at(b, entry + 8)? as usize;
            for _ in 0..aux_count {
                names.push(c_str(b, strtab + u32_at(b, aux + 8)? as usize)?);
                let next = u32_at(b, aux + 12)? as usize;
                if next == 0 {
                    break;
                }
                aux += next;
            }
            let next = u32_at(b, entry + 12)? as usize;
            if next == 0 {
                break;
            }
            entry += next;
        }
    }
    names.sort();
    names.dedup();
    Ok(names)
}

/// The highest `GLIBC_x.y` an ELF file requires (`None`: no glibc version at all).
pub fn highest_glibc(b: &[u8]) -> Result<Option<Version>, String> {
    Ok(elf_required_versions(b)?
        .iter()
        .filter_map(|n| glibc_version(n))
        .max())
}

/// The DLL names a PE32+ file imports (its import directory), as written in the file.
pub fn pe_imports(b: &[u8]) -> Result<Vec<String>, String> {
    if b.get(..2) != Some(b"MZ") {
        return Err("not a PE file (no MZ header)".into());
    }
    let pe = u32_at(b, 0x3c)? as usize;
    if b.get(pe..pe + 4) != Some(b"PE\0\0") {
        return Err("not a PE file (no PE signature)".into());
    }
    let coff = pe + 4;
    let sections = usize::from(u16_at(b, coff + 2)?);
    let optional = coff + 20;
    let optional_size = usize::from(u16_at(b, coff + 16)?);
    if u16_at(b, optional)? != 0x20b {
        return Err("not a PE32+ (64-bit) file".into());
    }
    // Data directory 1 (imports) of a PE32+ optional header.
    let import_rva = u32_at(b, optional + 112 + 8)? as usize;
    let table = optional + optional_size;
    let offset_of = |rva: usize| -> Result<usize, String> {
        for i in 0..sections {
            let s = table + i * 40;
            let size = u32_at(b, s + 8)? as usize;
            let va = u32_at(b, s + 12)? as usize;
            let raw = u32_at(b, s + 20)? as usize;
            if (va..va + size).contains(&rva) {
                return Ok(rva - va + raw);
            }
        }
        Err(format!("address {rva:#x} is in no section"))
    };
    let mut names = Vec::new();
    if import_rva == 0 {
        return Ok(names);
    }
    let mut descriptor = offset_of(import_rva)?;
    for _ in 0..4096 {
        let name_rva = u32_at(b, descriptor + 12)? as usize;
        if name_rva == 0 {
            break;
        }
        names.push(c_str(b, offset_of(name_rva)?)?);
        descriptor += 20;
    }
    Ok(names)
}

/// DLLs every Windows 10+ system has; a binary importing others needs files shipped beside it.
pub fn is_system_dll(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    const SYSTEM: &[&str] = &[
        "kernel32.dll",
        "ntdll.dll",
        "msvcrt.dll",
        "ucrtbase.dll",
        "bcryptprimitives.dll",
        "bcrypt.dll",
        "advapi32.dll",
        "userenv.dll",
        "ws2_32.dll",
        "user32.dll",
        "shell32.dll",
        "ole32.dll",
    ];
    SYSTEM.contains(&n.as_str()) || n.starts_with("api-ms-win-")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glibc_versions_parse_and_order() {
        assert_eq!(glibc_version("GLIBC_2.17"), Some(vec![2, 17]));
        assert_eq!(glibc_version("GLIBC_2.2.5"), Some(vec![2, 2, 5]));
        assert_eq!(glibc_version("GCC_3.0"), None);
        assert!(glibc_version("GLIBC_2.34") > glibc_version("GLIBC_2.17"));
        assert!(glibc_version("GLIBC_2.2.5") < glibc_version("GLIBC_2.17"));
    }

    /// This test executable is linked natively against this machine's glibc (2.36 here), so
    /// it requires more than 2.17: the reader must see that, or the floor test would pass
    /// everything.
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    #[test]
    fn a_native_binary_needs_a_recent_glibc() {
        let exe = std::fs::read(std::env::current_exe().unwrap()).unwrap();
        let names = elf_required_versions(&exe).unwrap();
        assert!(names.iter().any(|n| n.starts_with("GLIBC_")), "{names:?}");
        let highest = highest_glibc(&exe).unwrap().unwrap();
        assert!(highest >= vec![2, 34], "{highest:?}");
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        assert!(elf_required_versions(b"not elf").is_err());
        assert!(elf_required_versions(b"\x7fELF\x02\x01").is_err());
        assert!(pe_imports(b"MZ").is_err());
        assert!(pe_imports(b"\x7fELF").is_err());
        let mut fake = vec![0u8; 0x100];
        fake[..2].copy_from_slice(b"MZ");
        fake[0x3c] = 0x40;
        fake[0x40..0x44].copy_from_slice(b"PE\0\0");
        assert!(pe_imports(&fake).is_err());
    }

    #[test]
    fn system_dlls_are_known() {
        assert!(is_system_dll("KERNEL32.dll"));
        assert!(is_system_dll("api-ms-win-core-synch-l1-2-0.dll"));
        assert!(!is_system_dll("libgcc_s_seh-1.dll"));
        assert!(!is_system_dll("libwinpthread-1.dll"));
    }
}
