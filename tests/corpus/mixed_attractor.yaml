# Corner: the attractor's mix of reaching and blocking (DESIGN section 3: T
# inside the X fixpoint). Free moves; the environment promises e -> s; the
# singleton goals are !e & s and !e & !s. Whenever e' is false the system can
# pick s' to hit the goal it chases; while the environment keeps e true the
# system keeps s false, and e -> s fails: the environment breaks its
# promise. Mixing the two input by input wins: realizable in both modes.
env_vars:
  e: bool
sys_vars:
  s: bool
env_prog:
  - "e -> s"
sys_prog:
  - "!e & s"
  - "!e & !s"
