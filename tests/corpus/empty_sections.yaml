# Corner: empty sections (DESIGN sections 1 and 6). Every section is given and
# empty, in each of YAML's spellings (nothing, ~, null, []). Empty lists are
# TRUE, and empty env_prog / sys_prog mean one assumption / guarantee TRUE,
# so every state wins: realizable in both modes. Reading an empty sys_prog as
# "no guarantee to meet, so nothing can be met" would go wrong either way.
env_vars:
  x: bool
sys_vars:
  y: "0..2"
env_init:
sys_init: ~
env_safety: null
sys_safety: []
env_prog: []
sys_prog: []
