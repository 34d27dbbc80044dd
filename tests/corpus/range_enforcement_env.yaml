# Corner: range enforcement on the environment (DESIGN section 1: x' in range
# is an assumption). x in 0..5 may only step up by one or jump above 5; in
# range only x + 1 is left, so the environment has no legal input at x = 5
# and the system wins there. Every play reaches x = 5, so every state wins
# although the goal is FALSE: realizable in both modes. Letting x' be 6 or 7
# would let the environment go on and win.
env_vars:
  x: "0..5"
sys_vars:
  y: bool
env_safety:
  - "x' = x + 1 | x' > 5"
sys_prog:
  - "FALSE"
