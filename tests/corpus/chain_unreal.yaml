# Corner: a chain of singleton goals the environment breaks. The goals are
# x & y = 0 and !x & y = 3; the environment promises nothing and keeps x at
# its initial value (it may also change it, the system cannot stop it), so
# one of the two never holds: unrealizable in both modes.
env_vars:
  x: bool
sys_vars:
  y: "0..3"
sys_safety:
  - "y' <= y + 1"
  - "y <= y' + 1"
sys_prog:
  - "x & y = 0"
  - "!x & y = 3"
