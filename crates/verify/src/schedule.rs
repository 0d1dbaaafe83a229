//! The pool: several runs against one reference side by side on this
//! machine ([`run_all`]).

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use crate::error::HarnessError;
use crate::measure::{Reference, RunResult};
use crate::run::{Options, Progress, Run};

/// Run several runs against one reference ([`Run::cross_check`]) and return
/// their results in the given order. With more than one run the runs go side by side on a local rayon
/// pool of N workers (`threads`, default: all cores, at most one per plan),
/// each worker running one SPH run at a time with `threads / plans` threads
/// (one thread when there are at least as many runs as workers). SPH
/// results do not depend on the thread count, so this changes the wall
/// time only (on the 2-core CI machine ≈ 1.5–2× less than running the small
/// d_p = 4 mm cases one after another on 2 threads each, which scale
/// poorly). `order` is the execution order: the pool takes the runs first
/// in, first out, so the slowest run given first starts first and the
/// workers finish together; the first error in plan order is returned. A
/// worker that finds nothing left to start hands its threads to the run
/// started last (the one with the most work left; the run picks them up
/// between steps, `sph::RunOptions::thread_budget`), so no core idles while
/// a run is left. The same runs can go to separate processes instead
/// (docs/usage.md §3.2).
pub fn run_all(
    plans: &[Run],
    order: &[usize],
    reference: &Reference,
    threads: Option<usize>,
    progress: &mut Progress,
) -> Result<Vec<RunResult>, HarnessError> {
    let total = threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let workers = total.min(plans.len()).max(1);
    if workers == 1 {
        let opts = Options {
            threads,
            ..Default::default()
        };
        return plans
            .iter()
            .map(|p| p.cross_check(reference, &opts, progress))
            .collect();
    }
    let per_run = (total / plans.len()).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .thread_name(|i| format!("roughbed-run-{i}"))
        .build()
        .map_err(|e| HarnessError::Pool(e.to_string()))?;
    let slots: Vec<Mutex<Option<Result<RunResult, HarnessError>>>> =
        plans.iter().map(|_| Mutex::new(None)).collect();
    let shared = Mutex::new(progress);
    let tasks = order.iter().filter(|&&i| i < plans.len()).count();
    let started = AtomicUsize::new(0);
    // each run's thread budget, and the runs going (in the order they started)
    let budgets: Vec<Arc<AtomicUsize>> = plans
        .iter()
        .map(|_| Arc::new(AtomicUsize::new(per_run)))
        .collect();
    let running = Mutex::new(Vec::<usize>::new());
    pool.scope_fifo(|scope| {
        for &i in order.iter().filter(|&&i| i < plans.len()) {
            let (slots, shared) = (&slots, &shared);
            let (started, budgets, running) = (&started, &budgets, &running);
            scope.spawn_fifo(move |_| {
                started.fetch_add(1, Ordering::SeqCst);
                running.lock().unwrap_or_else(|e| e.into_inner()).push(i);
                let plan = &plans[i];
                let opts = Options {
                    threads: Some(per_run),
                    thread_budget: Some(budgets[i].clone()),
                    ..Default::default()
                };
                // the run goes on its own OS thread, the worker waits for it:
                // a rayon worker waiting inside `sph::run` (which installs
                // the run's own pool) would steal and start the next queued
                // run on its stack, so more runs than workers would go at
                // once and out of order
                let r = std::thread::scope(|t| {
                    t.spawn(|| {
                        plan.cross_check(reference, &opts, &mut |l, p| {
                            let mut f = shared.lock().unwrap_or_else(|e| e.into_inner());
                            f(l, p)
                        })
                    })
                    .join()
                    .unwrap_or_else(|_| Err(HarnessError::Panicked(plan.label.clone())))
                });
                let mut run = running.lock().unwrap_or_else(|e| e.into_inner());
                run.retain(|&j| j != i);
                if started.load(Ordering::SeqCst) == tasks {
                    // nothing left to start: this worker's threads go to the
                    // run that started last
                    if let Some(&j) = run.last() {
                        budgets[j]
                            .fetch_add(budgets[i].load(Ordering::SeqCst).max(1), Ordering::SeqCst);
                    }
                }
                drop(run);
                *slots[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
            });
        }
    });
    slots
        .into_iter()
        .enumerate()
        .map(|(i, s)| {
            s.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .unwrap_or(Err(HarnessError::NotScheduled(i)))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use physics::Case;

    /// Side-by-side runs give the same results, in plan order, as one after
    /// the other (the SPH result does not depend on the thread count).
    #[test]
    fn side_by_side_runs_equal_sequential_runs_in_plan_order() {
        let case = Case::bundled("laminar", &[]).unwrap().unwrap();
        let reference = Reference::new(&case, 1.0, 0.0).unwrap();
        let window = crate::run::Window {
            average_from: 0.02,
            t_end: 0.04,
        };
        let plans: Vec<Run> = ["0.0005", "0.001"]
            .iter()
            .map(|dp| {
                let c = case
                    .with_overrides(&[&format!("sph.particle_spacing={dp}")])
                    .unwrap();
                Run::of_study(format!("d_p {dp}"), &c, 1.0, window, None)
            })
            .collect();
        let one = run_all(&plans, &[0, 1], &reference, Some(1), &mut |_, _| {}).unwrap();
        let two = run_all(&plans, &[1, 0], &reference, Some(2), &mut |_, _| {}).unwrap();
        assert!(one[0].output.stats.total_steps > 10);
        for (a, b) in one.iter().zip(&two) {
            assert_eq!(a.label, b.label);
            assert_eq!(a.output.history, b.output.history);
            assert_eq!(a.output.profile.u, b.output.profile.u);
        }
        assert_eq!(two[0].case.sph.particle_spacing, 0.0005);
    }
}
