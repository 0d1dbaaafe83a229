//! What an SPH run will cost, estimated before it starts: particles,
//! memory, steps and wall time.

/// Resident memory of a run per particle (bytes): particles, neighbour
/// grid, forces, averaging. Measured (maximum resident set of
/// `/usr/bin/time -v`, paper case from rest, one thread): 6.9 MB at 950
/// particles, 36.6 MB at 48 000, 126 MB at 188 800, i.e. 635 B per
/// particle; 10 % added for the history a long run keeps.
const BYTES_PER_PARTICLE: f64 = 700.0;

/// Resident memory of the program without particles (bytes), from the
/// same measurement.
const BYTES_BASE: f64 = 7e6;

/// Particle-steps per second per thread assumed for the estimate: the
/// mixing length's 1.59 M on one thread of an idle AMD EPYC core
/// (docs/performance.md), rounded down for a shared machine.
const STEP_RATE_PER_THREAD: f64 = 1.0e6;

/// What an SPH run will cost, estimated before it starts.
pub(super) struct Cost {
    pub(super) particles: u64,
    pub(super) memory_bytes: f64,
    steps: f64,
    pub(super) wall_seconds: f64,
    threads: usize,
}

impl Cost {
    /// The particle count of the case's grid (fluid over L x (H - z_b),
    /// wall rows under it), the steps to run `span` seconds at the Courant
    /// limit dt = cfl h / (c0 + u_max), and the wall time at
    /// [`STEP_RATE_PER_THREAD`].
    pub(super) fn of(case: &physics::Case, span: f64, u_max: f64, threads: Option<usize>) -> Cost {
        let dp = case.sph.particle_spacing;
        let columns = (case.sph.length / dp).round().max(1.0);
        let rows = (case.column_height() / dp).round().max(1.0);
        let particles = (columns * (rows + case.wall_layers() as f64)) as u64;
        let dt = case.sph.cfl * case.smoothing_length() / (case.sph.sound_speed + u_max);
        let steps = (span.max(0.0) / dt).ceil();
        let threads = threads
            .or_else(|| std::thread::available_parallelism().ok().map(|n| n.get()))
            .unwrap_or(1)
            .max(1);
        Cost {
            particles,
            memory_bytes: BYTES_BASE + BYTES_PER_PARTICLE * particles as f64,
            steps,
            wall_seconds: particles as f64 * steps / (STEP_RATE_PER_THREAD * threads as f64),
            threads,
        }
    }

    pub(super) fn line(&self) -> String {
        format!(
            "sph run: {} particles, about {} of memory, about {:.0} steps, estimated wall time \
             {} on {} thread(s) (at {:.1} M particle-steps/s per thread)",
            self.particles,
            bytes(self.memory_bytes),
            self.steps,
            crate::commands::progress::hms(self.wall_seconds),
            self.threads,
            STEP_RATE_PER_THREAD / 1e6
        )
    }
}

/// `b` bytes in MB or GB.
pub(super) fn bytes(b: f64) -> String {
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else {
        format!("{:.0} MB", b / 1e6)
    }
}

/// The machine's memory (bytes): MemTotal of /proc/meminfo; `None` where
/// there is no such file.
pub(super) fn machine_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}
