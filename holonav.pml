<?xml version="1.0" encoding="UTF-8" ?>
<!-- The Choregraphe project. qipkg and Choregraphe take this file's folder as the package's
     root, so it lives next to manifest.xml and names everything by its path from there. -->
<Package name="holonav" format_version="4">
    <Manifest src="manifest.xml" />
    <BehaviorDescriptions>
        <BehaviorDescription name="behavior" src="behaviors/calibrate-head" xar="behavior.xar" />
        <BehaviorDescription name="behavior" src="behaviors/calibrate-base" xar="behavior.xar" />
        <BehaviorDescription name="behavior" src="behaviors/navigate" xar="behavior.xar" />
    </BehaviorDescriptions>
    <Dialogs />
    <Resources>
        <File name="holonav_box" src="behaviors/lib/holonav_box.py" />
    </Resources>
    <Topics />
    <IgnoredPaths />
</Package>
