# The cabinet with nothing on the shelf: free-space tracking (paip_control tests, bench-control).
name: empty_cabinet
seed: 0
objects: []
targets: [[0.46, 0.30, 0.10]]
