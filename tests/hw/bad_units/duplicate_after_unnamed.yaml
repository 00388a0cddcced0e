# Bad unit file: a projector without a name, then two of one name. The duplicate names the item
# that has the name by its place in the list (projectors[1]), not by how many names came before.
# expect: 7 | key 'projectors[0].name' | a name of 1 to 64
# expect: 9 | key 'projectors[2].name' | 'a' is already projectors[1]
name: bad
projectors:
  - {width: 800, height: 600}
  - {name: a, width: 800, height: 600}
  - {name: a, width: 800, height: 600}
