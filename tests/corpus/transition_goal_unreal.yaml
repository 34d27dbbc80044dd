# Corner: a transition goal the environment can deny (DESIGN section 7).
# y must change infinitely often, but after an input x' true it must stay.
# The environment keeps x true forever (it promises nothing), so y never
# changes again: unrealizable in both modes. Read as a state goal, !(y' <-> y)
# would be meaningless; read on transitions it is the step that matters.
env_vars:
  x: bool
sys_vars:
  y: bool
sys_safety:
  - "x' -> (y' <-> y)"
sys_prog:
  - "!(y' <-> y)"
