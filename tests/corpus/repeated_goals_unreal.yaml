# Corner: repeated guarantees on an unrealizable spec (singletons, no env
# vars). y may only grow; the goals are y = 2, y = 0 and y = 2 again. Once at
# 2 the system can never return to 0, and from 0 it must reach 2: no play
# meets both infinitely often. Merging the repeat must not hide that:
# unrealizable in both modes.
env_vars: {}
sys_vars:
  y: "0..2"
sys_safety:
  - "y' >= y"
sys_prog:
  - "y = 2"
  - "y = 0"
  - "y = 2"
