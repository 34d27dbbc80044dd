# Corner: a system deadlock (DESIGN section 1). After the input x' true the
# system has no legal output (sys_safety "!x'"), and that state is lost. The
# environment may pick x' true from every state, so no state wins, although
# the goal is TRUE (empty sys_prog): unrealizable in both modes.
env_vars:
  x: bool
sys_vars:
  y: bool
sys_safety:
  - "!x'"
sys_prog: []
