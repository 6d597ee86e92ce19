H
-- Limits: an endless loop inside pcall (100000 instructions).
print(pcall(function() while true do end end))
