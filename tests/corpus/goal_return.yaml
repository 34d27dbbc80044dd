# Corner: one singleton goal must be returned to (DESIGN section 3: with n = 1
# the chain asks s1 in cpre(A({s1})), not s1 in A({s1}), which always holds).
# y must strictly increase until it sticks at 2; the goal y = 0 can be an
# initial state but is never reached again. []<> (y = 0) fails on every
# play: unrealizable in both modes, even from the goal itself.
env_vars:
  x: bool
sys_vars:
  y: "0..2"
env_safety:
  - "x' <-> x"
sys_init:
  - "y = 0"
sys_safety:
  - "y' > y | (y = 2 & y' = 2)"
sys_prog:
  - "y = 0 & !x"
