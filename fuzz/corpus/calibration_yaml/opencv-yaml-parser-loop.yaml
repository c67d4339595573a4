%YAML:1.
 n:""
m  -
 