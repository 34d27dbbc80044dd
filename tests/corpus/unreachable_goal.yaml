# Corner: an unreachable goal. y may never become 3 (sys_safety "y' != 3"),
# so the second goal y = 3 holds at most in the initial state. The first
# goal is easy, and the environment makes no assumption the system could
# break: unrealizable in both modes.
env_vars:
  x: bool
sys_vars:
  y: "0..3"
sys_safety:
  - "y' != 3"
sys_prog:
  - "y = 0"
  - "y = 3"
