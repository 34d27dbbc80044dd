# Corner: an environment deadlock the system forces (DESIGN sections 1 and 9).
# env_safety "!y" leaves the environment no legal input in any state where y
# is true, and such a state is won by the system. The system sets y' true at
# once, after any input, so every state wins although the only guarantee is
# FALSE: realizable in both modes. The system wins only by making the
# environment break its safety assumption.
env_vars:
  x: bool
sys_vars:
  y: bool
env_safety:
  - "!y"
sys_prog:
  - "FALSE"
