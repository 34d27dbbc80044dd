# Corner: unsatisfiable env_init (DESIGN sections 1 and 9). The environment has
# no allowed initial input, so the spec is vacuously realizable in both init
# modes, even though the system could never move (sys_safety FALSE) and its
# goal is FALSE.
env_vars:
  x: bool
  n: "0..2"
sys_vars:
  y: bool
env_init:
  - "x"
  - "n = 1 -> !x"
  - "n != 0 & n != 2"
sys_safety:
  - "FALSE"
sys_prog:
  - "FALSE"
