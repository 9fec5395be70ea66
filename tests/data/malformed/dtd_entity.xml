<?xml version="1.0"?>
<!DOCTYPE mujoco [<!ENTITY a "aaaa">]>
<mujoco/>
