# Snakemake profile for Slurm clusters (Snakemake 7, the version Debian 12 ships):
#   snakemake -s workflow/Snakefile --profile workflow/profiles/slurm --config corpus=... out=...
# Each job is one sbatch submission; `artimate` must be on PATH on the compute nodes (or
# pass --config artimate=/path/to/artimate). Adjust partition, time and memory to the site.
cluster: "sbatch --parsable --job-name=artimate-{rule}-{wildcards} --cpus-per-task={threads} --mem={resources.mem_mb} --time={resources.runtime} --output=slurm-%j.out"
default-resources:
  - mem_mb=4000
  - runtime=60
jobs: 100
latency-wait: 60
restart-times: 1
rerun-incomplete: true
printshellcmds: true
