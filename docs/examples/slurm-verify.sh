#!/bin/bash
# `roughbed verify` on a Slurm cluster (docs/usage.md §3.2): plan here,
# one job-array task per SPH run, and a collect job that starts when every
# task has ended and writes report.md, summary.json and the figures.
#
#   docs/examples/slurm-verify.sh OUT_DIR [verify options ...]
#   docs/examples/slurm-verify.sh "$SCRATCH/verify" --quick
#
# OUT_DIR must be on a file system the compute nodes share. `roughbed`
# must be on the PATH of the jobs (or give its full path below). The
# same script serves `converge` and `sweep --sph`: replace `plan verify`.
set -euo pipefail

OUT=${1:?usage: $0 OUT_DIR [verify options ...]}
shift
PLAN="$OUT/plan.json"

# the plan prints one `  run I: label` line per run
N=$(roughbed plan verify "$@" --out "$PLAN" | grep -c '^  run ')
echo "planned $N run(s) in $PLAN"

# one task per run; an SPH run of the small cases scales poorly beyond a
# core or two, so give each task one core (--threads follows the allocation)
ARRAY=$(sbatch --parsable \
    --job-name=roughbed-run \
    --array="0-$((N - 1))" \
    --cpus-per-task=1 \
    --time=04:00:00 \
    --output="$OUT/slurm-run-%a.out" \
    --wrap="roughbed run-plan '$PLAN' --index \$SLURM_ARRAY_TASK_ID --threads \$SLURM_CPUS_PER_TASK")
echo "submitted array job $ARRAY"

# afterany, not afterok: when a task failed, collect still runs and names
# the runs whose results are missing (rerun those with run-plan --index I)
COLLECT=$(sbatch --parsable \
    --job-name=roughbed-collect \
    --dependency="afterany:$ARRAY" \
    --cpus-per-task=1 \
    --time=00:30:00 \
    --output="$OUT/slurm-collect.out" \
    --wrap="roughbed collect '$PLAN'")
echo "submitted collect job $COLLECT: report in $OUT/report.md, exit 4 when a gate failed"
