#!/bin/bash
# mk3.sh NAME WALLMASS SEED  (S1000 I0.2 mu0 N500 H25, fixed 5-strain transient, 30 strain)
cat > $1.json <<EOT
{"name": "$1", "points": [{"S": 1000, "I": 0.2, "mu_p": 0}],
 "system": {"grains": 500, "height": 25, "polydispersity": 0.2, "restitution": 0.5, "kt_over_kn": 0.5, "seed": $3, "wall_mass_ratio": $2},
 "convergence": {"transient_strain": 5, "max_transient_strain": 0, "min_strain": 2, "max_strain": 30, "rel_tol": 0},
 "measure": {"sample_strain": 0.01, "gamma_pdf": false}}
EOT
