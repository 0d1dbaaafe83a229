//! Checkpoints: the particle state, the running averages and the history in
//! one binary file, written atomically (`physics::io::atomic_write`).
//!
//! Layout (version 2): magic `RBSPHCK\0`, format version (u32), case hash
//! (u64, of the case with `sph.t_end`, `sph.average_from` and
//! `sph.checkpoint_every` neutralised so a run can be extended), length of the
//! resolved case as TOML (u64), that text (UTF-8), payload length (u64),
//! payload, FNV-1a checksum of case text and payload (u64). Version 1 files
//! (no case text; checksum of the payload) are still read. All numbers
//! little-endian; floats stored bit-exactly, so a resumed run is bitwise
//! identical to an uninterrupted one. The stored case lets `roughbed sph
//! --resume DIR` run without repeating the case options and lets a refused
//! resume name the keys that differ (docs/usage.md §2.3).

use std::path::Path;

use physics::numeric::fnv1a;
use physics::Case;

use crate::averaging::{BinAccumulator, PlaneAccumulator, WindowAccumulator};
use crate::particles::{Kind, Particles};
use crate::{HistoryRow, SphError};

const MAGIC: &[u8; 8] = b"RBSPHCK\0";
/// Current format version.
pub const VERSION: u32 = 2;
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
    let text = case.to_toml().into_bytes();
    let mut out = Vec::with_capacity(payload.len() + text.len() + 48);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&case_hash(case).to_le_bytes());
    out.extend_from_slice(&(text.len() as u64).to_le_bytes());
    out.extend_from_slice(&text);
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&payload);
    let mut summed = text;
    summed.extend_from_slice(&payload);
    out.extend_from_slice(&fnv1a(&summed).to_le_bytes());
    out
}

/// The parts of a checkpoint file whose frame (magic, version, lengths,
/// checksum) is intact; the case hash is not compared.
struct Frame<'a> {
    hash: u64,
    /// The resolved case as TOML (version 2 files).
    case_text: Option<&'a str>,
    payload: &'a [u8],
}

fn frame<'a>(bytes: &'a [u8], bad: &dyn Fn(String) -> SphError) -> Result<Frame<'a>, SphError> {
    if bytes.len() < 28 || &bytes[..8] != MAGIC {
        return Err(bad("not a roughbed SPH checkpoint (bad magic)".into()));
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap());
    let hash = u64::from_le_bytes(bytes[12..20].try_into().unwrap());
    let read_len = |at: usize| -> Option<usize> {
        bytes
            .get(at..at + 8)
            .map(|b| u64::from_le_bytes(b.try_into().unwrap()) as usize)
    };
    let truncated = |expected: String| {
        bad(format!(
            "truncated or padded: {} bytes, header says {expected}",
            bytes.len()
        ))
    };
    match version {
        1 => {
            let len = read_len(20).unwrap_or(usize::MAX);
            let total = 28usize.saturating_add(len).saturating_add(8);
            if bytes.len() != total {
                return Err(truncated(total.to_string()));
            }
            let payload = &bytes[28..28 + len];
            let sum = u64::from_le_bytes(bytes[28 + len..].try_into().unwrap());
            if sum != fnv1a(payload) {
                return Err(bad("checksum mismatch (corrupt file)".into()));
            }
            Ok(Frame {
                hash,
                case_text: None,
                payload,
            })
        }
        2 => {
            let lens = read_len(20)
                .filter(|&tl| tl <= bytes.len())
                .and_then(|tl| read_len(28 + tl).map(|pl| (tl, pl)));
            let Some((tl, pl)) = lens else {
                return Err(truncated("more".into()));
            };
            let total = 36usize
                .saturating_add(tl)
                .saturating_add(pl)
                .saturating_add(8);
            if bytes.len() != total {
                return Err(truncated(total.to_string()));
            }
            let text = &bytes[28..28 + tl];
            let payload = &bytes[36 + tl..36 + tl + pl];
            let sum = u64::from_le_bytes(bytes[36 + tl + pl..].try_into().unwrap());
            let mut summed = text.to_vec();
            summed.extend_from_slice(payload);
            if sum != fnv1a(&summed) {
                return Err(bad("checksum mismatch (corrupt file)".into()));
            }
            let case_text = std::str::from_utf8(text)
                .map_err(|_| bad("the stored case is not UTF-8 (corrupt file)".into()))?;
            Ok(Frame {
                hash,
                case_text: Some(case_text),
                payload,
            })
        }
        v => Err(bad(format!(
            "format version {v}, this build reads versions 1 and {VERSION}"
        ))),
    }
}

/// The keys whose values differ between two cases (`key = then in the
/// checkpoint, now now`), ignoring the keys a resume may change.
fn differing_keys(then: &Case, now: &Case) -> Vec<String> {
    fn flat(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, String)>) {
        match v {
            serde_json::Value::Object(m) => {
                for (k, v) in m {
                    let key = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    flat(&key, v, out);
                }
            }
            v => out.push((prefix.to_string(), v.to_string())),
        }
    }
    let (mut a, mut b) = (Vec::new(), Vec::new());
    flat("", &serde_json::to_value(then).unwrap_or_default(), &mut a);
    flat("", &serde_json::to_value(now).unwrap_or_default(), &mut b);
    let free = [
        "name",
        "description",
        "sph.t_end",
        "sph.average_from",
        "sph.checkpoint_every",
    ];
    a.iter()
        .filter(|(k, _)| !free.contains(&k.as_str()))
        .filter_map(|(k, va)| {
            let vb = b.iter().find(|(kb, _)| kb == k).map(|(_, v)| v.as_str());
            (vb != Some(va.as_str())).then(|| {
                format!(
                    "{k} = {va} in the checkpoint, {} now",
                    vb.unwrap_or("absent")
                )
            })
        })
        .collect()
}

/// What a checkpoint says about itself, before it is matched to a case.
#[derive(Debug, Clone)]
pub struct Info {
    /// The case the run was started with (`None` for a version-1 file).
    pub case: Option<Case>,
    /// Simulated time of the checkpoint (s).
    pub t: f64,
    /// Steps done.
    pub step: u64,
}

/// Read the frame of `dir/checkpoint.bin` (magic, version, lengths,
/// checksum) and the case and time it holds, without comparing cases.
pub fn info(dir: &Path) -> Result<Info, SphError> {
    let path = dir.join(FILE);
    let origin = path.display().to_string();
    let bytes = std::fs::read(&path).map_err(|e| SphError::Checkpoint {
        path: origin.clone(),
        why: format!("cannot read: {e}"),
    })?;
    let bad = |why: String| SphError::Checkpoint {
        path: origin.clone(),
        why,
    };
    let f = frame(&bytes, &bad)?;
    let mut d = Dec(f.payload, 0);
    let t = d.f64().map_err(bad)?;
    let step = d.u64().map_err(bad)?;
    let case = match f.case_text {
        Some(text) => Some(
            Case::from_toml(text, &format!("case stored in {origin}"), &[])
                .map_err(|e| bad(format!("stored case unreadable: {e}")))?,
        ),
        None => None,
    };
    Ok(Info { case, t, step })
}

/// Decode a snapshot, refusing foreign, mismatched or truncated files.
pub fn decode(case: &Case, bytes: &[u8], origin: &str) -> Result<Snapshot, SphError> {
    let bad = |why: String| SphError::Checkpoint {
        path: origin.to_string(),
        why,
    };
    let f = frame(bytes, &bad)?;
    if f.hash != case_hash(case) {
        let diff = f
            .case_text
            .and_then(|t| Case::from_toml(t, origin, &[]).ok())
            .map(|then| differing_keys(&then, case))
            .unwrap_or_default();
        let what = if diff.is_empty() {
            format!("hash {:016x}, this case {:016x}", f.hash, case_hash(case))
        } else {
            diff.join("; ")
        };
        return Err(bad(format!(
            "written for a different case ({what}); resume with the same case file and --set \
             options, or with --resume DIR alone (the checkpoint holds its case)"
        )));
    }
    let payload = f.payload;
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

#[cfg(test)]
mod tests {
    use super::*;

    fn snapshot(case: &Case) -> Snapshot {
        let bins = BinAccumulator::new(case.bed.level, case.flow.depth, case.sph.particle_spacing);
        let planes = PlaneAccumulator::new(&bins);
        Snapshot {
            t: 0.5,
            step: 7,
            k_sample: 3,
            dt: 1e-4,
            parts: Particles {
                x: vec![0.1, 0.2],
                z: vec![0.0, 0.01],
                u: vec![0.2, 0.3],
                w: vec![0.0, 0.0],
                rho: vec![1000.0, 1000.1],
                mass: vec![0.016, 0.016],
                kind: vec![Kind::Fluid, Kind::Wall],
                id: vec![0, 1],
            },
            bins,
            windows: WindowAccumulator::new(0.0, 1.0),
            planes,
            history: Vec::new(),
        }
    }

    #[test]
    fn version_1_files_are_still_read() {
        let case = Case::paper();
        let s = snapshot(&case);
        let v2 = encode(&case, &s);
        let tl = u64::from_le_bytes(v2[20..28].try_into().unwrap()) as usize;
        let payload = &v2[36 + tl..v2.len() - 8];
        let mut v1 = Vec::new();
        v1.extend_from_slice(MAGIC);
        v1.extend_from_slice(&1u32.to_le_bytes());
        v1.extend_from_slice(&v2[12..20]);
        v1.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        v1.extend_from_slice(payload);
        v1.extend_from_slice(&fnv1a(payload).to_le_bytes());
        assert_eq!(decode(&case, &v1, "v1").unwrap(), s);
        assert_eq!(decode(&case, &v2, "v2").unwrap(), s);
    }

    #[test]
    fn a_mismatch_names_the_keys_and_info_gives_case_and_time() {
        let case = Case::paper();
        let v2 = encode(&case, &snapshot(&case));
        let other = case
            .with_overrides(&["sph.cfl=0.15", "flow.slope=0.003", "sph.t_end=99"])
            .unwrap();
        let m = decode(&other, &v2, "ck").unwrap_err().to_string();
        assert!(
            m.contains("sph.cfl = 0.3 in the checkpoint, 0.15 now"),
            "{m}"
        );
        assert!(
            m.contains("flow.slope = 0.004 in the checkpoint, 0.003 now"),
            "{m}"
        );
        assert!(!m.contains("t_end"), "{m}");
        let dir = std::env::temp_dir().join(format!("roughbed-ck-info-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(FILE), &v2).unwrap();
        let i = info(&dir).unwrap();
        assert_eq!((i.t, i.step), (0.5, 7));
        assert_eq!(i.case.unwrap(), case);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
