//! How much memory the machine has free, to refuse runs that cannot fit before they allocate.

/// Bytes of memory available to new allocations (Linux: `MemAvailable` of `/proc/meminfo`);
/// `None` where that is not known, and then nothing is refused.
pub(crate) fn available_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

#[cfg(test)]
mod tests {
    #[test]
    #[cfg(target_os = "linux")]
    fn linux_reports_available_memory() {
        let bytes = super::available_bytes().expect("MemAvailable in /proc/meminfo");
        assert!(bytes > 1 << 20, "{bytes} bytes available");
    }
}
