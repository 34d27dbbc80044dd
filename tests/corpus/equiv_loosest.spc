# Corner: '<->' is looser than '->': False <-> (False -> True) is False.
# Were '<->' tighter, (False <-> False) -> True would be True.
SYS: y;
SYSTRANS: [](False <-> False -> True);
