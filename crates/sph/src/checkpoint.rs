//! Checkpoints: the particle state, the running averages and the history in
//! one binary file, written atomically (`physics::io::atomic_write`).
//!
//! Layout: magic `RBSPHCK\0`, format version (u32), case hash (u64, of the
//! case with `sph.t_end` and `sph.checkpoint_every` neutralised so a run can
//! be extended), payload length (u64), payload, FNV-1a checksum of the
//! payload (u64). All numbers little-endian; floats stored bit-exactly, so a
//! resumed run is bitwise identical to an uninterrupted one.

use std::path::Path;

use physics::Case;

use crate::averaging::{BinAccumulator, PlaneAccumulator, WindowAccumulator};
use crate::particles::{Kind, Particles};
use crate::{HistoryRow, SphError};

const MAGIC: &[u8; 8] = b"RBSPHCK\0";
/// Current format version.
pub const VERSION: u32 = 1;
/// File name inside the checkpoint directory.
pub const FILE: &str = "checkpoint.bin";

/// Everything a resumed run needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    pub t: f64,
    pub step: u64,
    pub k_sample: u64,
    /// Last time step (s) (recorded in the history rows).
    pub dt: f64,
    pub parts: Particles,
    pub bins: BinAccumulator,
    pub windows: WindowAccumulator,
    pub planes: PlaneAccumulator,
    pub history: Vec<HistoryRow>,
}

/// Hash identifying the case of a checkpoint.
pub fn case_hash(case: &Case) -> u64 {
    let mut c = case.clone();
    c.sph.t_end = 0.0;
    c.sph.checkpoint_every = 0.0;
    c.sph.average_from = 0.0;
    c.hash()
}

fn fnv(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

struct Enc(Vec<u8>);
impl Enc {
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn fs(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        v.iter().for_each(|x| self.f64(*x));
    }
}

struct Dec<'a>(&'a [u8], usize);
impl Dec<'_> {
    fn u64(&mut self) -> Result<u64, String> {
        let b = self
            .0
            .get(self.1..self.1 + 8)
            .ok_or("payload ends early (truncated file)")?;
        self.1 += 8;
        Ok(u64::from_le_bytes(b.try_into().unwrap()))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn len(&mut self) -> Result<usize, String> {
        let n = self.u64()? as usize;
        if n > self.0.len() {
            return Err("corrupt length field".into());
        }
        Ok(n)
    }
    fn fs(&mut self) -> Result<Vec<f64>, String> {
        let n = self.len()?;
        (0..n).map(|_| self.f64()).collect()
    }
}

/// Encode a snapshot.
pub fn encode(case: &Case, s: &Snapshot) -> Vec<u8> {
    let mut e = Enc(Vec::new());
    e.f64(s.t);
    e.u64(s.step);
    e.u64(s.k_sample);
    e.f64(s.dt);
    let p = &s.parts;
    for v in [&p.x, &p.z, &p.u, &p.w, &p.rho, &p.mass] {
        e.fs(v);
    }
    e.u64(p.len() as u64);
    p.kind.iter().for_each(|k| e.u64(*k as u64));
    p.id.iter().for_each(|k| e.u64(*k as u64));
    e.f64(s.bins.z0);
    e.f64(s.bins.width);
    e.f64(s.bins.top);
    e.u64(s.bins.sums.len() as u64);
    s.bins
        .sums
        .iter()
        .for_each(|b| b.iter().for_each(|v| e.f64(*v)));
    e.u64(s.bins.time_samples);
    e.f64(s.windows.length);
    e.f64(s.windows.start);
    e.u64(s.windows.windows.len() as u64);
    for (a, b) in &s.windows.windows {
        e.fs(a);
        e.fs(b);
    }
    e.fs(&s.planes.z);
    s.planes
        .sums
        .iter()
        .for_each(|b| b.iter().for_each(|v| e.f64(*v)));
    e.u64(s.planes.samples);
    e.u64(s.history.len() as u64);
    for h in &s.history {
        for v in [
            h.t,
            h.q,
            h.kinetic_energy,
            h.u_max,
            h.density_spread,
            h.dt,
            h.z_mean,
        ] {
            e.f64(v);
        }
    }
    let payload = e.0;
    let mut out = Vec::with_capacity(payload.len() + 40);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&case_hash(case).to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    out.extend_from_slice(&fnv(&payload).to_le_bytes());
    out
}

/// Decode a snapshot, refusing foreign, mismatched or truncated files.
pub fn decode(case: &Case, bytes: &[u8], origin: &str) -> Result<Snapshot, SphError> {
    let bad = |why: String| SphError::Checkpoint {
        path: origin.to_string(),
        why,
    };
    if bytes.len() < 28 || &bytes[..8] != MAGIC {
        return Err(bad("not a roughbed SPH checkpoint (bad magic)".into()));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
    if version != VERSION {
        return Err(bad(format!(
            "format version {version}, this build reads version {VERSION}"
        )));
    }
    let hash = u64::from_le_bytes(bytes[12..20].try_into().unwrap());
    if hash != case_hash(case) {
        return Err(bad(format!(
            "written for a different case (hash {hash:016x}, this case {:016x}); \
             resume with the same case file and --set options",
            case_hash(case)
        )));
    }
    let len = u64::from_le_bytes(bytes[20..28].try_into().unwrap()) as usize;
    if bytes.len() != 28 + len + 8 {
        return Err(bad(format!(
            "truncated or padded: {} bytes, header says {}",
            bytes.len(),
            28 + len + 8
        )));
    }
    let payload = &bytes[28..28 + len];
    let sum = u64::from_le_bytes(bytes[28 + len..].try_into().unwrap());
    if sum != fnv(payload) {
        return Err(bad("checksum mismatch (corrupt file)".into()));
    }
    let mut d = Dec(payload, 0);
    (|| -> Result<Snapshot, String> {
        let t = d.f64()?;
        let step = d.u64()?;
        let k_sample = d.u64()?;
        let dt = d.f64()?;
        let x = d.fs()?;
        let z = d.fs()?;
        let u = d.fs()?;
        let w = d.fs()?;
        let rho = d.fs()?;
        let mass = d.fs()?;
        let n = d.len()?;
        let kind = (0..n)
            .map(|_| {
                Ok(match d.u64()? {
                    0 => Kind::Fluid,
                    1 => Kind::Wall,
                    k => return Err(format!("bad particle kind {k}")),
                })
            })
            .collect::<Result<Vec<_>, String>>()?;
        let id = (0..n)
            .map(|_| d.u64().map(|v| v as u32))
            .collect::<Result<Vec<_>, _>>()?;
        if [x.len(), z.len(), u.len(), w.len(), rho.len(), mass.len()]
            .iter()
            .any(|&l| l != n)
        {
            return Err("particle arrays of different lengths".into());
        }
        let parts = Particles {
            x,
            z,
            u,
            w,
            rho,
            mass,
            kind,
            id,
        };
        let z0 = d.f64()?;
        let width = d.f64()?;
        let top = d.f64()?;
        let nb = d.len()?;
        let mut sums = Vec::with_capacity(nb);
        for _ in 0..nb {
            let mut b = [0.0; 12];
            for v in &mut b {
                *v = d.f64()?;
            }
            sums.push(b);
        }
        let bins = BinAccumulator {
            z0,
            width,
            top,
            sums,
            time_samples: d.u64()?,
        };
        let length = d.f64()?;
        let start = d.f64()?;
        let nw = d.len()?;
        let mut ws = Vec::with_capacity(nw);
        for _ in 0..nw {
            ws.push((d.fs()?, d.fs()?));
        }
        let windows = WindowAccumulator {
            length,
            start,
            windows: ws,
        };
        let pz = d.fs()?;
        let mut psums = Vec::with_capacity(pz.len());
        for _ in 0..pz.len() {
            psums.push([d.f64()?, d.f64()?, d.f64()?]);
        }
        let planes = PlaneAccumulator {
            z: pz,
            sums: psums,
            samples: d.u64()?,
        };
        let nh = d.len()?;
        let mut history = Vec::with_capacity(nh);
        for _ in 0..nh {
            history.push(HistoryRow {
                t: d.f64()?,
                q: d.f64()?,
                kinetic_energy: d.f64()?,
                u_max: d.f64()?,
                density_spread: d.f64()?,
                dt: d.f64()?,
                z_mean: d.f64()?,
            });
        }
        if d.1 != payload.len() {
            return Err("trailing data after the payload".into());
        }
        Ok(Snapshot {
            t,
            step,
            k_sample,
            dt,
            parts,
            bins,
            windows,
            planes,
            history,
        })
    })()
    .map_err(bad)
}

/// Write `dir/checkpoint.bin` atomically.
pub fn write(dir: &Path, case: &Case, s: &Snapshot) -> Result<(), SphError> {
    let path = dir.join(FILE);
    physics::io::atomic_write(&path, &encode(case, s)).map_err(|e| SphError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Read `dir/checkpoint.bin`.
pub fn read(dir: &Path, case: &Case) -> Result<Snapshot, SphError> {
    let path = dir.join(FILE);
    let bytes = std::fs::read(&path).map_err(|e| SphError::Checkpoint {
        path: path.display().to_string(),
        why: format!("cannot read: {e}"),
    })?;
    decode(case, &bytes, &path.display().to_string())
}
