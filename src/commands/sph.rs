//! `roughbed sph`: run the 2-D SPH model with a progress bar, checkpoints,
//! averaged profiles (CSV), plane-flux stresses, history, VTK snapshots.
//! Ctrl-C writes a final checkpoint and the averages so far.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::Context;
use serde::Serialize;

use super::progress::SphBars;
use super::{out_dir, write_file, CaseArgs, InputError, Verbosity};

const EXAMPLES: &str = "\
Examples:
  roughbed sph --set sph.particle_spacing=0.004 --t-end 5      quick paper-case run
  roughbed sph --init column --init-scale 0.7                  start from 0.7 x the 1-D profile
  roughbed sph cases/laminar.toml --vtk-every 0.1              laminar film with ParaView snapshots
  roughbed sph --resume out/sph-kazemi2017 --t-end 30          continue a run (same case and --set)

Writes into --out (default out/sph-<case>): profile.csv (time-averaged bins:
z, z_mean, u, w, rho, p, tau_model, tau_visc, tau_reynolds, tau_total, drag,
u_rms, w_rms, samples; SI units in the header), planeflux.csv (x-momentum flux
through horizontal planes by pair-force kind), history.csv (q, kinetic
energy, max|u|, density spread, dt), windows.csv (<u> per bin per time
window), summary.json, checkpoint.bin and vtk/particles_*.vtk.
Exit code 3 on a blow-up.";

#[derive(Debug, clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Physical end time (s); default sph.t_end of the case.
    #[arg(long, value_name = "T")]
    pub t_end: Option<f64>,
    /// Output directory (default out/sph-<case>, or the --resume directory).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Initial state: rest or column (init-scale x the steady 1-D profile);
    /// same as --set sph.init=...
    #[arg(long, value_name = "rest|column")]
    pub init: Option<String>,
    /// Scale of the 1-D profile for --init column; same as --set sph.init_scale=...
    #[arg(long, value_name = "S")]
    pub init_scale: Option<f64>,
    /// Resume from the checkpoint in DIR (the case and --set options must match).
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Write a VTK snapshot every T seconds of simulated time.
    #[arg(long, value_name = "T")]
    pub vtk_every: Option<f64>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

#[derive(Serialize)]
struct Summary<'a> {
    case: &'a str,
    case_hash: String,
    t_end: f64,
    interrupted: bool,
    steady: bool,
    trend: f64,
    q_mean: f64,
    q_1d: Option<f64>,
    stats: &'a sph::RunStats,
    /// Share of the plane-flux total carried by pressure pairs at mid-depth.
    pressure_share_mid_depth: f64,
    nu_numerical_mid_depth: f64,
    scheme: &'a physics::case::SphSettings,
    turbulence: &'a physics::case::Turbulence,
}

pub fn run(args: Args, v: Verbosity) -> anyhow::Result<()> {
    let mut case = args.case.load_for_sph()?;
    let mut sets = Vec::new();
    if let Some(i) = &args.init {
        if i != "rest" && i != "column" {
            return Err(InputError(format!("--init {i}: expected `rest` or `column`")).into());
        }
        sets.push(format!("sph.init={i}"));
    }
    if let Some(s) = args.init_scale {
        sets.push(format!("sph.init_scale={s}"));
    }
    if !sets.is_empty() {
        let s: Vec<&str> = sets.iter().map(String::as_str).collect();
        case = case.with_overrides(&s)?;
    }
    if let Some(t) = args.t_end {
        if !(t.is_finite() && t > 0.0) {
            return Err(InputError(format!("--t-end {t}: must be a time > 0 (s)")).into());
        }
    }
    if let Some(e) = args.vtk_every {
        if !(e.is_finite() && e > 0.0) {
            return Err(InputError(format!("--vtk-every {e}: must be a time > 0 (s)")).into());
        }
    }
    if let Some(r) = &args.resume {
        let file = r.join(sph::checkpoint::FILE);
        if !file.is_file() {
            return Err(InputError(format!(
                "--resume {}: no checkpoint there ({} not found); start the run with --out {} first",
                r.display(),
                file.display(),
                r.display()
            ))
            .into());
        }
    }
    let out = match (&args.out, &args.resume) {
        (Some(o), _) => out_dir(Some(o), "sph", &case)?,
        (None, Some(r)) => out_dir(Some(r), "sph", &case)?,
        (None, None) => out_dir(None, "sph", &case)?,
    };
    let ck_dir = args.resume.clone().unwrap_or_else(|| out.clone());
    // the 1-D steady profile: seeds --init column and is the reference for q
    let need_profile = case.sph.init == physics::Init::Column && args.resume.is_none();
    let steady = match column::solve_steady(&case) {
        Ok(s) => Some(s),
        Err(e) if need_profile => {
            return Err(anyhow::Error::new(e).context("1-D column solve for --init column"))
        }
        Err(_) => None,
    };
    let init_profile = match (&steady, need_profile) {
        (Some(st), true) => {
            let s = case.sph.init_scale;
            Some(
                (0..=400)
                    .map(|k| {
                        let z = case.bed.level + case.column_height() * k as f64 / 400.0;
                        (z, s * st.velocity_at(z))
                    })
                    .collect(),
            )
        }
        _ => None,
    };
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // a second handler in the same process (tests) is not an error here
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::Relaxed));
    }
    let t_end = args.t_end.unwrap_or(case.sph.t_end);
    super::warn_sph_settings(&case, v);
    if t_end <= case.sph.average_from && v != Verbosity::Quiet {
        // legitimate for a spin-up to be resumed later with a longer --t-end
        eprintln!(
            "warning: --t-end {t_end} s is not later than sph.average_from = {} s: nothing \
             will be averaged (profile.csv holds no samples); resume with a later --t-end \
             or lower sph.average_from",
            case.sph.average_from
        );
    }
    let opts = sph::RunOptions {
        init_profile,
        t_end,
        checkpoint_dir: Some(ck_dir.clone()),
        resume: args.resume.is_some(),
        stop: Some(stop.clone()),
        vtk_every: args.vtk_every,
        vtk_dir: Some(out.join("vtk")),
        threads: args.threads,
        ..Default::default()
    };
    if args.vtk_every.is_some() {
        std::fs::create_dir_all(out.join("vtk"))
            .with_context(|| format!("cannot create {}", out.join("vtk").display()))?;
    }
    let q1 = steady.as_ref().map(|s| s.summary.q);
    let mut bars = SphBars::new(v).with_reference(q1);
    let label = case.name.clone();
    let result = sph::run(&case, &opts, &mut |p| bars.update(&label, p));
    bars.finish();
    let res = result.with_context(|| format!("SPH run of case `{}`", case.name))?;
    write_file(&out.join("profile.csv"), res.profile.to_csv().as_bytes())?;
    write_file(
        &out.join("planeflux.csv"),
        res.plane_flux.to_csv().as_bytes(),
    )?;
    write_file(
        &out.join("history.csv"),
        sph::history_csv(&res.history).as_bytes(),
    )?;
    let mut w = String::from("t0_s,t1_s,bin,z_m,u_m_s\n");
    for win in &res.windows {
        for (k, u) in win.u.iter().enumerate() {
            let z = res.profile.z.get(k).copied().unwrap_or(f64::NAN);
            w.push_str(&format!("{},{},{k},{z:.6e},{u:.9e}\n", win.t0, win.t1));
        }
    }
    write_file(&out.join("windows.csv"), w.as_bytes())?;
    let pf = &res.plane_flux;
    let mid = 0.5 * (case.bed.level + case.bed.roughness_height + case.flow.depth);
    let k = (0..pf.z.len())
        .min_by(|&a, &b| {
            (pf.z[a] - mid)
                .abs()
                .partial_cmp(&(pf.z[b] - mid).abs())
                .unwrap()
        })
        .unwrap_or(0);
    let (share, nu_num) = if pf.z.is_empty() {
        (f64::NAN, f64::NAN)
    } else {
        (pf.pressure[k] / pf.total[k], pf.nu_numerical[k])
    };
    let summary = Summary {
        case: &case.name,
        case_hash: format!("{:016x}", case.hash()),
        t_end,
        interrupted: res.interrupted,
        steady: res.steady,
        trend: res.trend,
        q_mean: res.q_mean,
        q_1d: q1,
        stats: &res.stats,
        pressure_share_mid_depth: share,
        nu_numerical_mid_depth: nu_num,
        scheme: &case.sph,
        turbulence: &case.turbulence,
    };
    write_file(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )?;
    if v != Verbosity::Quiet {
        let st = &res.stats;
        println!(
            "{}: t = {:.3} s{}, {} steps, {} fluid + {} wall particles, {:.2} M particle-steps/s, dt = {:.3e} s ({} limit)",
            case.name,
            st.t,
            if res.interrupted { " (interrupted)" } else { "" },
            st.total_steps,
            st.fluid_particles,
            st.wall_particles,
            st.particle_steps_per_second / 1e6,
            st.dt,
            st.dt_limit
        );
        let rel = q1.map_or(String::new(), |q| {
            format!(" = {:.3} x the 1-D q", res.q_mean / q)
        });
        println!(
            "mean q over the averaging window {:.5e} m^2/s{rel}; trend {:+.4} ({})",
            res.q_mean,
            res.trend,
            if res.steady { "steady" } else { "NOT steady" }
        );
        println!(
            "pressure-pair share of the mid-depth stress {:.1} % (numerical viscosity {:.2e} m^2/s)",
            100.0 * share,
            nu_num
        );
        println!("wrote {}", out.display());
    }
    if res.interrupted {
        eprintln!(
            "interrupted: checkpoint and averages so far written; resume with --resume {}",
            ck_dir.display()
        );
    }
    Ok(())
}
