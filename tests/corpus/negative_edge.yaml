# Corner: an all-negative range at its edges (-8..-1: eight values, three
# bits after the offset). y counts down from -1 to -8 and then jumps back,
# written as a difference, y' - y = 7, so the encoding must subtract exactly.
# The goals y = -8 and y = -1 are singletons (no env vars): the decomposed
# solver chains them. Realizable in both modes.
env_vars: {}
sys_vars:
  y: "-8..-1"
sys_init:
  - "y = -1"
sys_safety:
  - "y' = y - 1 | y' - y = 7"
sys_prog:
  - "y = -8"
  - "y = -1"
