# Corner: sys_init reads the environment's initial value (DESIGN section 1).
# x and y are both frozen and the goal is y <-> x, so a state wins exactly
# when y already equals x. sys_init "y <-> x" makes every allowed initial
# state such a state: realizable in both modes. (Without the sys_init,
# --init all would be unrealizable.)
env_vars:
  x: bool
sys_vars:
  y: bool
env_safety:
  - "x' <-> x"
sys_init:
  - "y <-> x"
sys_safety:
  - "y' <-> y"
sys_prog:
  - "y <-> x"
