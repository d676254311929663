# pcsph on Snakemake: what to run. Paths are relative to the directory snakemake runs in
# (the repository root, or --directory DIR). docs/workflow_engine.md explains every key.

# The pcsph binary (`cargo install --path .` puts it on PATH; or target/release/pcsph).
pcsph: pcsph
# Everything the workflow writes goes under this directory.
results: results
# The baked-boundary cache shared by every job ($PCSPH_CACHE_DIR); on a cluster it must be on
# a file system all nodes see.
cache_dir: results/cache

# Resources from `pcsph scene cost --json`: memory = factor × the estimated solver memory +
# base; runtime = factor × the estimated seconds + base (minutes). The estimate is measured on
# the node that runs the cost job, with the job's thread count.
resources:
  mem_factor: 2.0
  mem_base_mb: 300
  runtime_factor: 2.0
  runtime_base_min: 2
  # The cost probes themselves (a few steps; before any estimate exists).
  cost_mem_mb: 2000
  cost_runtime_min: 10

# Slurm only (profiles/slurm): partition and account of every job; empty: the cluster's default.
slurm:
  partition: ""
  account: ""

# Shots: a run as a chain of time-limited jobs. `links`: how many `--resume` jobs follow the
# start job (frame 0); `auto` chooses enough that no link's estimated runtime exceeds
# max_link_min. A killed link is retried (`retries`) and goes on from its last frame.
shots:
  dambreak2d_preview:
    scene: scenes/dambreak2d.toml
    preview: true          # or `spacing: 0.04`
    until: 0.9             # default: the scene's [frames] end
    threads: 2
    links: auto
    max_link_min: 60
    retries: 2
    render: false          # true: POV-Ray frames (the scene needs "pov" in [output] formats)
  # A scene made from a DEM first (`pcsph scene from-dem`):
  # hugo_drop:
  #   dem: tests/data/dem/landlab_hugo_site.asc
  #   from_dem: ["--water", "box:5.5,2.5,0.3,7,4,0.6", "--spacing", "0.03",
  #              "--velocity", "0.5,0,0", "--until", "0.4"]
  #   preview: true
  #   threads: 2
  #   links: 2
  #   render: true

# Rendering: one job per chunk of frames, then the video when ffmpeg is installed.
render:
  width: 1280
  height: 720
  aa: 0.3
  chunk: 10                # frames per job
  threads: 1               # povray threads per job
  seconds_per_frame: 30    # POV-Ray is not estimated by pcsph: the runtime is chunk × this
  mem_mb: 1000

# Sweeps: one job per cell (`pcsph sweep --cell K`, one thread each), then the merge.
sweeps:
  dambreak2d_tiny:
    scene: scenes/dambreak2d.toml
    methods: [wcsph, bao2009]
    c: [20, 30]
    dt: [2e-4]
    iterations: [5]
    eos: [ideal_gas]
    spacing: 0.05
    until: 0.1
