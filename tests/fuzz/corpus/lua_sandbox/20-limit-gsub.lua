H
-- Limits: an endless loop in a gsub callback (a C call: no yield).
print(pcall(string.gsub, "abc", "%w", function() while true do end end))
