# Corner: Mealy turns (DESIGN section 1). The environment moves x first and
# the system, seeing x', copies it into y' in the same step. y is then true
# exactly as often as x, and the environment promises x infinitely often, so
# []<> y holds. Under a Moore reading (y' chosen before x') the copy would be
# impossible. Every state wins, so both init modes say realizable.
# The goal y holds in two states (x free): not a singleton.
env_vars:
  x: bool
sys_vars:
  y: bool
env_prog:
  - "x"
sys_safety:
  - "y' <-> x'"
sys_prog:
  - "y"
