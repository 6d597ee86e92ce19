@
-- S1: ava.csv.write with columns = a number, not a list of names.
ava.csv.write("x.csv", { { a = 1 } }, { columns = 5 })
