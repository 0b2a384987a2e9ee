# The AV drives as a noise-free IDM human, with the env's human IDM parameters.
defaults:
  - idm_schema
  - _self_
