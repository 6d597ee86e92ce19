@
-- S1: ava.compare.format_table with a number, not { columns =, rows = }.
ava.compare.format_table(5)
