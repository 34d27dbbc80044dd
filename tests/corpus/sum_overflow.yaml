# Corner: a sum wider than its operands (a, b in 0..3, two bits each, a' + b'
# up to 6). The system must store the sum of the new inputs in c, 0..3. When
# the environment picks a' + b' > 3 the system has no legal output, and it
# may do so from every state: unrealizable in both modes. A two-bit adder
# that wrapped 3 + 1 to 0 would find an output every time.
env_vars:
  a: "0..3"
  b: "0..3"
sys_vars:
  c: "0..3"
sys_safety:
  - "c' = a' + b'"
sys_prog:
  - "c = 3"
