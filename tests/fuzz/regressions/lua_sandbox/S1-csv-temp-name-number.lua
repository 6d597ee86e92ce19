@
-- S1: ava.csv.temp_name (exported helper) with a number, not a path.
ava.csv.temp_name(5)
