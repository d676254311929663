# This machine: jobs run side by side up to its cores, each with the threads the Snakefile
# gives it (memory and runtime are recorded but only limit anything with --resources).
#   snakemake --profile workflow/profiles/local [TARGET]
cores: all
printshellcmds: true
rerun-incomplete: true
keep-going: true
show-failed-logs: true
