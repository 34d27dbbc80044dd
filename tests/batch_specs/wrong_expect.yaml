# Realizable, but it expects otherwise: a failure of the batch.
env_vars: {x: bool}
sys_vars: {y: bool}
sys_safety: ["y' <-> x'"]
env_prog: ["x"]
sys_prog: ["y"]
expect: unrealizable
