#!/bin/sh
# The stability boundaries of docs/stability.md (run from the repository root; each scene
# takes a few minutes on 2 cores).
set -e
PCSPH=${PCSPH:-target/release/pcsph}
nice -n 10 $PCSPH sweep scenes/hydrostatic2d.toml --boundary --beyond-kappa --until 0.5 --jobs 2 --out docs/boundary/hydrostatic2d
nice -n 10 $PCSPH sweep scenes/dambreak2d.toml --boundary --beyond-kappa --spacing 0.05 --until 0.4 --jobs 2 --out docs/boundary/dambreak2d
nice -n 10 $PCSPH sweep scenes/wetbed.toml --boundary --beyond-kappa --spacing 0.02 --until 0.04 --c 3.5,5,7,10,14,20 --settings wcsph,bao2009:k5:beta1:delta0.1 --jobs 2 --out docs/boundary/wetbed
