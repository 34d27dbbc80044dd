# Corner: '->' associates to the left: (False -> False) -> False is False.
# Read to the right, False -> (False -> False) would be True.
ENV: x;
SYS: y;
SYSTRANS: [] False -> False -> False;
