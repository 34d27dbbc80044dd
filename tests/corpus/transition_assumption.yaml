# Corner: a transition assumption (primed env_prog, DESIGN section 7). The
# environment promises that x changes infinitely often; the system must set
# y' exactly when x rises (x false, x' true) and wants y infinitely often.
# A fair environment makes x rise infinitely often, and an unfair one breaks
# its assumption: realizable in both modes. Without the assumption the
# environment could keep x still and win. The goal y holds in two states:
# general solver.
env_vars:
  x: bool
sys_vars:
  y: bool
env_prog:
  - "x' ^ x"
sys_safety:
  - "y' <-> (x' & !x)"
sys_prog:
  - "y"
