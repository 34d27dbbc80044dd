# Corner: the two init modes disagree (DESIGN section 1). y can never change,
# and the goal asks for y infinitely often, so exactly the states with y win.
# sys_init is empty: forall-exists lets the system start with y true
# (realizable); --init all also demands the initial state with y false
# (unrealizable).
env_vars:
  x: bool
sys_vars:
  y: bool
sys_init: []
sys_safety:
  - "y' <-> y"
sys_prog:
  - "y"
