# Corner: a larger game (100 states) with singleton goals that each fix both
# players. On a line of cells 0..9 an obstacle e and a robot s each move by at
# most one cell a step; the robot may not step onto the obstacle's new cell,
# but the two may swap places. The obstacle promises to visit both ends; the
# robot must infinitely often be at one end while the obstacle is at the
# other. It waits at 0 until the obstacle reaches 9 (when the obstacle comes
# to 0 it swaps the robot aside, and the robot walks back), then does the
# same at 9. The robot is never stuck (it has two or three cells to choose
# from, the obstacle takes one): realizable in both modes.
env_vars:
  e: "0..9"
sys_vars:
  s: "0..9"
env_safety:
  - "e' <= e + 1 & e <= e' + 1"
env_prog:
  - "e = 0"
  - "e = 9"
sys_safety:
  - "s' <= s + 1 & s <= s' + 1"
  - "s' != e'"
sys_prog:
  - "s = 0 & e = 9"
  - "s = 9 & e = 0"
