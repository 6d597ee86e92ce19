@
-- S1: ava.csv.read with numbers = a number, not a list of names.
ava.csv.read(DATA, { numbers = 5 })
