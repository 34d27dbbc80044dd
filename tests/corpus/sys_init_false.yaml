# Corner: unsatisfiable sys_init (DESIGN section 1). No initial y exists, for
# any x: forall-exists is unrealizable (the environment has an initial input,
# x false or true, that the system cannot answer). --init all asks that every
# state with env_init and sys_init win; there is none, so it is vacuously
# realizable (as in slugs; gr1c's ALL_INIT would say unrealizable).
env_vars:
  x: bool
sys_vars:
  y: bool
sys_init:
  - "y"
  - "!y"
sys_prog:
  - "y"
