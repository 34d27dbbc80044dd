# Corner: a win by blocking only (DESIGN section 9, not well-separated). The
# goal is FALSE, so the system can only win by making the environment fail
# its assumption []<> x. While y is true the environment must keep x false;
# the system sets y' true at every step: realizable in both modes.
env_vars:
  x: bool
sys_vars:
  y: bool
env_safety:
  - "y -> !x'"
env_prog:
  - "x"
sys_prog:
  - "FALSE"
