# Corner: environment deadlock, with the init modes disagreeing. The
# environment has no legal input once y = 3, but y never changes, so only the
# states with y = 3 win (the goal is FALSE). forall-exists: the system starts
# at y = 3, realizable. --init all: y = 0..2 are initial too, unrealizable.
env_vars:
  x: bool
sys_vars:
  y: "0..3"
env_safety:
  - "y != 3"
sys_safety:
  - "y' = y"
sys_prog:
  - "FALSE"
