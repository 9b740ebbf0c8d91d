<?xml version="1.0" encoding="UTF-8"?>
<!-- PLY has no type in shared-mime-info (2.2): this names one, model/x-ply, for
     polyshade.thumbnailer. Install with: xdg-mime install data/polyshade-ply.xml -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="model/x-ply">
    <comment>PLY 3D model</comment>
    <magic priority="50">
      <match type="string" value="ply\n" offset="0"/>
      <match type="string" value="ply\r\n" offset="0"/>
    </magic>
    <glob pattern="*.ply"/>
  </mime-type>
</mime-info>
