<?xml version="1.0" encoding="UTF-8"?>
<!-- The two mesh formats freedesktop's shared-mime-info does not define yet
     (OBJ and STL it does: model/obj, model/stl). -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="model/x-ply">
    <comment>PLY 3D model</comment>
    <magic><match type="string" value="ply" offset="0"/></magic>
    <glob pattern="*.ply"/>
  </mime-type>
  <mime-type type="model/x-off">
    <comment>OFF 3D model (Geomview Object File Format)</comment>
    <glob pattern="*.off"/>
  </mime-type>
</mime-info>
