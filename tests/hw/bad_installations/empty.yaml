# Bad installation: nothing at all.
# expect: 1 | document | a map of installation settings
