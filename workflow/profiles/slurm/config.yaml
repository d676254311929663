# A Slurm cluster (snakemake-executor-plugin-slurm): every job is an sbatch job with
# --cpus-per-task = its threads, --mem = mem_mb and --time = runtime (minutes), all set in the
# Snakefile from `pcsph scene cost --json`. Partition and account: `slurm:` in the config
# (workflow/config.yaml or --config slurm='{partition: P, account: A}').
#   snakemake --profile workflow/profiles/slurm prepare   # cost estimates + sweep plans
#   snakemake --profile workflow/profiles/slurm           # everything else
executor: slurm
jobs: 200
latency-wait: 60
printshellcmds: true
rerun-incomplete: true
keep-going: true
# A link of a shot killed at its time limit is retried (the Snakefile's retries) and resumes.
slurm-requeue: false
