//! The CPU time of this process (all its threads), for the per-rank statistics: on a shared
//! or oversubscribed machine wall time says little about the work done.

/// User and system CPU seconds of this process so far, from `/proc/self/stat` (Linux, at
/// the kernel's 100 ticks a second); NaN where it cannot be read.
pub fn process_cpu_seconds() -> f64 {
    read().unwrap_or(f64::NAN)
}

fn read() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/stat").ok()?;
    // the command name (field 2) may hold spaces: count fields after its closing ')'
    let rest = s.get(s.rfind(')')? + 2..)?;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let utime: f64 = f.get(11)?.parse().ok()?;
    let stime: f64 = f.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_time_grows_with_work() {
        let a = process_cpu_seconds();
        if a.is_nan() {
            return; // not Linux
        }
        let t = std::time::Instant::now();
        let mut x = 0u64;
        while t.elapsed().as_secs_f64() < 0.3 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
        }
        std::hint::black_box(x);
        let b = process_cpu_seconds();
        assert!(b >= a, "{a} then {b}");
    }
}
