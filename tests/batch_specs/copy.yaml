# Realizable: the system copies x, and x holds infinitely often.
env_vars: {x: bool}
sys_vars: {y: bool}
sys_safety: ["y' <-> x'"]
env_prog: ["x"]
sys_prog: ["y"]
