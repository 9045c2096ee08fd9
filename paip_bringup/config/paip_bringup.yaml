# Parameters of the whole graph, one section per node (used by the whole-graph runner).
# Filled in as each node lands; each package's own config/<package>.yaml holds its defaults.
