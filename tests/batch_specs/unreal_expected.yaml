# Unrealizable, as it says: the environment may keep x false for ever.
env_vars: {x: bool}
sys_vars: {y: bool}
sys_prog: ["x & y"]
expect: unrealizable
